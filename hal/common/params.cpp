// SPDX-License-Identifier: Apache-2.0
#include "hal/params.hpp"

namespace followd::hal {

void describe(core::FieldVisitor& f, CameraSourceParams& p) {
  f.choice("backend", p.backend, {"v4l2", "replay", "sim"}, "frame source");
  f.text("device", p.device, "V4L2 device node (backend = v4l2)");
  f.choice("pixel_format", p.pixel_format, {"YUYV", "MJPG"}, "V4L2 pixel format to negotiate");
  f.integer("width_px", p.width_px, {16, 8192}, "px", "requested frame width (the driver may adjust it)");
  f.integer("height_px", p.height_px, {16, 8192}, "px", "requested frame height");
  f.real("fps", p.fps, {1.0, 240.0}, "1/s", "requested frame rate (VIDIOC_S_PARM)");
  f.integer("buffers", p.buffers, {3, 32}, "1",
            "mmap capture buffers (>= 3: one filling, one queued, one held)");
  f.integer("retry_initial_ms", p.retry_initial_ms, {10, 60'000}, "ms",
            "first re-open delay after the device vanished");
  f.integer("retry_max_ms", p.retry_max_ms, {10, 600'000}, "ms", "re-open back-off doubles up to this");
  f.text("replay_path", p.replay_path, "video file or OTB image folder (backend = replay)");
  f.real("replay_fps", p.replay_fps, {0.0, 1000.0}, "1/s",
         "replay rate; 0 = the video's recorded rate (OTB image folders: 30)");
  f.boolean("replay_paced", p.replay_paced,
            "pace replay at replay_fps (false: as fast as frames are grabbed)");
  f.check(p.retry_max_ms >= p.retry_initial_ms, "retry_max_ms", "must be >= retry_initial_ms");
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

void describe(core::FieldVisitor& f, UltrasonicSensorParams& p) {
  f.text("name", p.name, "label used in logs and status", true);
  f.text("chip", p.chip, "gpiochip name or path (gpiod_chip_open_lookup)", true);
  f.integer("trigger_line", p.trigger_line, {0, 1023}, "line", "GPIO line offset driving TRIG (output)");
  f.integer("echo_line", p.echo_line, {0, 1023}, "line", "GPIO line offset reading ECHO (both-edge events)");
  f.check(p.trigger_line != p.echo_line, "echo_line", "trigger and echo must be different lines");
  f.real("forward_m", p.forward_m, {-2.0, 2.0}, "m", "mounted this far ahead of the wheel axis");
  f.real("left_m", p.left_m, {-2.0, 2.0}, "m", "mounted this far left of the centre line");
  f.real("yaw_deg", p.yaw_deg, {-180.0, 180.0}, "deg",
         "looking this far to the left of straight ahead (negative: right); the obstacle stop counts an echo "
         "when it can lie in the robot's path (servo.body_half_width_m)");
  f.real("cone_deg", p.cone_deg, {1.0, 120.0}, "deg", "full beam width");
}

std::vector<UltrasonicSensorParams> default_ultrasonic_layout() {
  UltrasonicSensorParams front;
  UltrasonicSensorParams left{"left", "gpiochip0", 5, 6, 0.0, 0.0, 40.0, 30.0};
  UltrasonicSensorParams right{"right", "gpiochip0", 16, 20, 0.0, 0.0, -40.0, 30.0};
  return {front, left, right};
}

void describe(core::FieldVisitor& f, RangeParams& p) {
  f.choice("backend", p.backend, {"gpio", "sim", "none"}, "ultrasonic range sensors");
  f.integer("median_samples", p.median_samples, {1, 15}, "1",
            "a sensor's reading is the median of its last this many pings (one ping per sensor per fl-range "
            "cycle, the sensors in turn)");
  f.real("temperature_c", p.temperature_c, {-40.0, 85.0}, "degC",
         "air temperature: speed of sound 331.3 + 0.606 T m/s");
  f.integer("no_echo_timeout_ms", p.no_echo_timeout_ms, {1, 200}, "ms",
            "wait this long for an echo (HC-SR04 holds ECHO high 38 ms when nothing returns)");
  f.integer("inter_ping_gap_ms", p.inter_ping_gap_ms, {0, 200}, "ms",
            "pause between pings so echoes of the last one die out");
  f.real("min_range_m", p.min_range_m, {0.0, 10.0}, "m", "shorter readings are invalid");
  f.real("max_range_m", p.max_range_m, {0.1, 10.0}, "m", "longer readings are invalid (no target)");
  f.real("sim_noise_std_m", p.sim_noise_std_m, {0.0, 1.0}, "m", "simulated sensors: Gaussian range noise");
  f.real("sim_no_echo_probability", p.sim_no_echo_probability, {0.0, 1.0}, "1",
         "simulated sensors: chance of a missing echo per ping");
  f.integer("sim_seed", p.sim_seed, {0, 2'147'483'647}, "1", "simulated sensors: noise seed");
  f.list("sensors",
         "one HC-SR04 (fired in turn with the others, one ping per fl-range cycle; servo.range_fresh_s "
         "bounds how "
         "many: a reading is replaced every sensors x max(1 / rate_hz, 1 ms + no_echo_timeout_ms + "
         "inter_ping_gap_ms))",
         p.sensors, [](core::FieldVisitor& s, UltrasonicSensorParams& sp) { describe(s, sp); });
  f.check(p.max_range_m > p.min_range_m, "max_range_m", "must exceed min_range_m");
  f.check(p.backend == "none" || !p.sensors.empty(), "sensors",
          "the range backend needs at least one [[range.sensors]] entry");
}

}  // namespace followd::hal
