// SPDX-License-Identifier: Apache-2.0
#pragma once
// Backend selection and settings for camera, drive and range sensors. Each
// backend's own settings live in its own struct and file (canopen_params.cpp,
// modbus_params.cpp, ...), assembled here.
#include <string>

#include "core/fields.hpp"

namespace followd::hal {

struct CameraSourceParams {
  std::string backend = "v4l2";          ///< v4l2 | replay | sim
  std::string device = "/dev/video0";    ///< V4L2 device node
  std::string pixel_format = "MJPG";     ///< YUYV | MJPG
  std::string replay_path;               ///< video file or OTB folder (backend = replay)
};

/// CANopen CiA 402 drives over SocketCAN (hal/linux/canopen_*).
struct CanopenParams {
  std::string interface = "can0";
  int left_node_id = 1;
  int right_node_id = 2;
};

/// Modbus-RTU dual-channel hub-motor driver (hal/linux/modbus_*).
struct ModbusParams {
  std::string serial_port = "/dev/ttyUSB0";
  int baud = 115200;
  int slave_id = 1;
};

struct DriveParams {
  std::string backend = "canopen";       ///< canopen | modbus | sim
  CanopenParams canopen;
  ModbusParams modbus;
};

struct RangeParams {
  std::string backend = "gpio";          ///< gpio | sim | none
};

void describe(core::FieldVisitor& f, CameraSourceParams& p);
void describe(core::FieldVisitor& f, CanopenParams& p);
void describe(core::FieldVisitor& f, ModbusParams& p);
void describe(core::FieldVisitor& f, DriveParams& p);
void describe(core::FieldVisitor& f, RangeParams& p);

}  // namespace followd::hal
