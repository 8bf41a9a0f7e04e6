// SPDX-License-Identifier: Apache-2.0
#include "hal/params.hpp"

namespace followd::hal {

void describe(core::FieldVisitor& f, CameraSourceParams& p) {
  f.choice("backend", p.backend, {"v4l2", "replay", "sim"}, "frame source");
  f.text("device", p.device, "V4L2 device node (backend = v4l2)");
  f.choice("pixel_format", p.pixel_format, {"YUYV", "MJPG"}, "V4L2 pixel format to negotiate");
  f.text("replay_path", p.replay_path, "video file or OTB image folder (backend = replay)");
  f.check(p.backend != "replay" || !p.replay_path.empty(), "replay_path",
          "backend = \"replay\" needs a replay_path");
}

void describe(core::FieldVisitor& f, DriveParams& p) {
  f.choice("backend", p.backend, {"canopen", "modbus", "sim"}, "motor controller");
  f.table("canopen", "CANopen CiA 402 drives over SocketCAN",
          [&](core::FieldVisitor& s) { describe(s, p.canopen); });
  f.table("modbus", "Modbus-RTU dual-channel hub-motor driver",
          [&](core::FieldVisitor& s) { describe(s, p.modbus); });
}

void describe(core::FieldVisitor& f, RangeParams& p) {
  f.choice("backend", p.backend, {"gpio", "sim", "none"}, "ultrasonic range sensors");
}

}  // namespace followd::hal
