// SPDX-License-Identifier: Apache-2.0
#pragma once
// Backend selection and settings for camera, drive and range sensors. Each
// backend's own settings live in its own struct and file (canopen_params.cpp,
// modbus_params.cpp, ...), assembled here.
#include <string>
#include <vector>

#include "core/fields.hpp"

namespace followd::hal {

struct CameraSourceParams {
  std::string backend = "v4l2";  ///< v4l2 | replay | sim
  // V4L2 (hal/linux/v4l2_*)
  std::string device = "/dev/video0";  ///< V4L2 device node
  std::string pixel_format = "MJPG";   ///< YUYV | MJPG
  int width_px = 640;                  ///< requested; the driver may adjust (logged)
  int height_px = 480;
  double fps = 30.0;           ///< requested frame rate
  int buffers = 4;             ///< mmap buffers (>= 3 so one is always queued)
  int retry_initial_ms = 100;  ///< first re-open delay after the device vanished
  int retry_max_ms = 2000;     ///< back-off doubles up to this
  // Replay (hal/sim/replay_camera)
  std::string replay_path;   ///< video file or OTB folder (backend = replay)
  double replay_fps = 0.0;   ///< 0: the video's recorded rate (image folders: 30)
  bool replay_paced = true;  ///< false: as fast as the consumer grabs
};

/// CANopen CiA 402 drives over SocketCAN (hal/linux/canopen_*). Times are in
/// ms because that is the unit of the CiA 301 objects they are written to
/// (0x1016, 0x1017, 0x1800:5); velocities are converted to drive units with
/// `velocity_counts_per_rad_s` (the drive's 0x60FF/0x606C unit).
struct CanopenParams {
  std::string interface = "can0";
  int left_node_id = 1;
  int right_node_id = 2;
  int master_node_id = 127;                          ///< our own node id (heartbeat COB-ID 0x700 + id)
  int master_heartbeat_ms = 50;                      ///< our heartbeat period (the drives consume it)
  int drive_heartbeat_timeout_ms = 250;              ///< drives' 0x1016 consumer time-out for our heartbeat
  std::string heartbeat_loss_action = "quick_stop";  ///< 0x6007: quick_stop | fault | disable_voltage
  int drive_heartbeat_ms = 100;                      ///< drives' own heartbeat period (0x1017)
  int drive_heartbeat_lost_ms = 350;                 ///< we call a drive lost after this silence
  int sdo_timeout_ms = 100;                          ///< per expedited SDO request
  int tpdo_period_ms = 10;                           ///< drives' TPDO event timer (0x1800:5)
  int feedback_stale_ms = 60;                        ///< older feedback is a fault (motors stopped)
  int state_change_timeout_ms = 500;                 ///< CiA 402 transition and quick-stop wait
  /// SCHED_FIFO priority of the master's bus thread fl-canopen (heartbeat
  /// producer, feedback, supervision); 0 = SCHED_OTHER. Above fl-capture
  /// (60), below fl-servo (80): at SCHED_OTHER it was starved by capture in
  /// the qemu daemon test (master heartbeat gaps up to 1.2 s) and the drives'
  /// consumer time-out stopped them.
  int bus_thread_priority = 70;
  double velocity_counts_per_rad_s = 651.8986469044033;  ///< 4096 counts/rev encoder: 4096 / 2pi
  double position_counts_per_rad = 651.8986469044033;
  double profile_acceleration_rad_s2 = 20.0;     ///< 0x6083 / 0x6084 (converted to counts/s^2)
  double quick_stop_deceleration_rad_s2 = 60.0;  ///< 0x6085
  bool invert_left = false;                      ///< motor positive is robot backward
  bool invert_right = true;                      ///< mirrored mounting: usual for the right wheel
};

/// Modbus-RTU dual-channel hub-motor driver (hal/linux/modbus_*).
struct ModbusRegisterMap {
  int control_mode = 0x200D;     ///< holding register: operating mode
  int control_word = 0x200E;     ///< holding register: enable / stop / clear fault
  int target_rpm_left = 0x2088;  ///< left target rpm; right target is the next register
  int feedback_block = 0x20A5;   ///< 8 registers: fault L, fault R, position L hi/lo,
                                 ///< position R hi/lo, actual speed L, actual speed R
  int mode_velocity = 3;         ///< control_mode value for velocity mode
  int cmd_enable = 0x08;
  int cmd_stop = 0x07;
  int cmd_clear_fault = 0x06;
};

struct ModbusParams {
  std::string serial_port = "/dev/ttyUSB0";
  int baud = 115200;
  std::string parity = "N";  ///< N | E | O (8 data bits, 1 stop bit)
  int slave_id = 1;
  int response_timeout_ms = 30;       ///< per request; libmodbus's own default is 500 ms
  int max_consecutive_failures = 3;   ///< failed transactions in a row before the drive faults
  int cycle_ms = 10;                  ///< bus cycle: write targets + read feedback
  int command_timeout_ms = 200;       ///< no command() for this long: the bus thread sends 0 rpm
  double actual_rpm_per_count = 0.1;  ///< scale of the actual-speed registers
  int counts_per_rev = 4096;          ///< encoder counts per wheel revolution
  double max_rpm = 300.0;             ///< commands are clamped to +-max_rpm
  bool invert_left = false;           ///< motor turns backwards for a positive command
  bool invert_right = true;           ///< mirrored mounting: right motor counts reversed
  ModbusRegisterMap registers;
};

struct DriveParams {
  std::string backend = "canopen";  ///< canopen | modbus | sim
  CanopenParams canopen;
  ModbusParams modbus;
};

/// One HC-SR04 on two GPIO lines of a gpiochip, and where it sits on the
/// robot: the servo's obstacle stop needs to know which echoes lie in the
/// robot's path (a sensor looking sideways sees what the front one's cone
/// misses: a pillar beside the path as the robot drives past it).
struct UltrasonicSensorParams {
  std::string name = "front";
  std::string chip = "gpiochip0";
  int trigger_line = 23;
  int echo_line = 24;
  double forward_m = 0.0;  ///< ahead of the wheel axis
  double left_m = 0.0;     ///< left of the centre line
  double yaw_deg = 0.0;    ///< pointing direction, CCW from straight ahead
  double cone_deg = 30.0;  ///< full beam width (HC-SR04: about 30 deg)
};

/// The default layout: one sensor straight ahead and one 40 deg to each
/// side, so that the beams (30 deg each) cover the robot's path from the
/// bumper on (one front sensor alone leaves a pillar at 35 deg, 0.6 m away,
/// unseen inside the path of a 0.6 m wide robot).
[[nodiscard]] std::vector<UltrasonicSensorParams> default_ultrasonic_layout();

struct RangeParams {
  std::string backend = "gpio";  ///< gpio | sim | none
  std::vector<UltrasonicSensorParams> sensors = default_ultrasonic_layout();
  int median_samples = 3;       ///< a reading: the median of the sensor's last this many pings
  double temperature_c = 20.0;  ///< air temperature for the speed of sound
  int no_echo_timeout_ms = 38;  ///< HC-SR04 holds echo high 38 ms when nothing returns
  int inter_ping_gap_ms = 10;   ///< pause between pings so echoes die out
  double min_range_m = 0.02;
  double max_range_m = 4.0;  ///< longer echoes are reported as invalid
  // Simulated sensors (hal/sim/range_sensor)
  double sim_noise_std_m = 0.01;
  double sim_no_echo_probability = 0.0;  ///< chance that a ping returns no echo
  int sim_seed = 1;
};

void describe(core::FieldVisitor& f, CameraSourceParams& p);
void describe(core::FieldVisitor& f, CanopenParams& p);
void describe(core::FieldVisitor& f, ModbusRegisterMap& p);
void describe(core::FieldVisitor& f, ModbusParams& p);
void describe(core::FieldVisitor& f, DriveParams& p);
void describe(core::FieldVisitor& f, UltrasonicSensorParams& p);
void describe(core::FieldVisitor& f, RangeParams& p);

}  // namespace followd::hal
