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

/// CANopen CiA 402 drives over SocketCAN (hal/linux/canopen_*). Times are in
/// ms because that is the unit of the CiA 301 objects they are written to
/// (0x1016, 0x1017, 0x1800:5); velocities are converted to drive units with
/// `velocity_counts_per_rad_s` (the drive's 0x60FF/0x606C unit).
struct CanopenParams {
  std::string interface = "can0";
  int left_node_id = 1;
  int right_node_id = 2;
  int master_node_id = 127;               ///< our own node id (heartbeat COB-ID 0x700 + id)
  int master_heartbeat_ms = 50;           ///< our heartbeat period (the drives consume it)
  int drive_heartbeat_timeout_ms = 250;   ///< drives' 0x1016 consumer time-out for our heartbeat
  std::string heartbeat_loss_action = "quick_stop";  ///< 0x6007: quick_stop | fault | disable_voltage
  int drive_heartbeat_ms = 100;           ///< drives' own heartbeat period (0x1017)
  int drive_heartbeat_lost_ms = 350;      ///< we call a drive lost after this silence
  int sdo_timeout_ms = 100;               ///< per expedited SDO request
  int tpdo_period_ms = 10;                ///< drives' TPDO event timer (0x1800:5)
  int feedback_stale_ms = 60;             ///< older feedback is a fault (motors stopped)
  int state_change_timeout_ms = 500;      ///< CiA 402 transition and quick-stop wait
  double velocity_counts_per_rad_s = 651.8986469044033;  ///< 4096 counts/rev encoder: 4096 / 2pi
  double position_counts_per_rad = 651.8986469044033;
  double profile_acceleration_rad_s2 = 20.0;  ///< 0x6083 / 0x6084 (converted to counts/s^2)
  double quick_stop_deceleration_rad_s2 = 60.0;  ///< 0x6085
  bool invert_left = false;               ///< motor positive is robot backward
  bool invert_right = true;               ///< mirrored mounting: usual for the right wheel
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
