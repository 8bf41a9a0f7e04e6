// SPDX-License-Identifier: Apache-2.0
#include "hal/params.hpp"

namespace followd::hal {

void describe(core::FieldVisitor& f, CanopenParams& p) {
  f.text("interface", p.interface, "SocketCAN interface name", true);
  f.integer("left_node_id", p.left_node_id, {1, 127}, "1", "CANopen node id of the left drive");
  f.integer("right_node_id", p.right_node_id, {1, 127}, "1", "CANopen node id of the right drive");
  f.integer("master_node_id", p.master_node_id, {1, 127}, "1",
            "our node id: the drives watch heartbeat COB-ID 0x700 + id");
  f.integer("master_heartbeat_ms", p.master_heartbeat_ms, {10, 1000}, "ms",
            "period of the heartbeat we produce");
  f.integer("drive_heartbeat_timeout_ms", p.drive_heartbeat_timeout_ms, {20, 5000}, "ms",
            "drives' consumer time-out for our heartbeat (0x1016); they stop on their own after it");
  f.choice("heartbeat_loss_action", p.heartbeat_loss_action, {"quick_stop", "fault", "disable_voltage"},
           "drives' reaction to a lost master (0x6007 = 3, 1, 2)");
  f.integer("drive_heartbeat_ms", p.drive_heartbeat_ms, {10, 1000}, "ms",
            "drives' heartbeat period (0x1017)");
  f.integer("drive_heartbeat_lost_ms", p.drive_heartbeat_lost_ms, {20, 5000}, "ms",
            "a drive silent for longer is lost: fault, motors stopped");
  f.integer("sdo_timeout_ms", p.sdo_timeout_ms, {5, 5000}, "ms", "expedited SDO request time-out");
  f.integer("tpdo_period_ms", p.tpdo_period_ms, {1, 1000}, "ms",
            "drives' feedback TPDO event timer (0x1800:5)");
  f.integer("feedback_stale_ms", p.feedback_stale_ms, {2, 5000}, "ms",
            "feedback older than this is a fault: motors stopped");
  f.integer("state_change_timeout_ms", p.state_change_timeout_ms, {10, 10000}, "ms",
            "wait for each CiA 402 state transition and for a quick stop to finish");
  f.integer("bus_thread_priority", p.bus_thread_priority, {0, 99}, "1",
            "SCHED_FIFO priority of the master's bus thread fl-canopen (heartbeat, feedback); 0 = "
            "SCHED_OTHER; tried, a refusal is reported, not fatal");
  f.real("velocity_counts_per_rad_s", p.velocity_counts_per_rad_s, {1e-3, 1e9}, "counts/(rad/s)",
         "drive velocity units (0x60FF, 0x606C) per wheel rad/s, gear ratio included");
  f.real("position_counts_per_rad", p.position_counts_per_rad, {1e-3, 1e9}, "counts/rad",
         "drive position units (0x6064) per wheel radian");
  f.real("profile_acceleration_rad_s2", p.profile_acceleration_rad_s2, {0.1, 1e4}, "rad/s^2",
         "profile acceleration and deceleration (0x6083, 0x6084)");
  f.real("quick_stop_deceleration_rad_s2", p.quick_stop_deceleration_rad_s2, {0.1, 1e4}, "rad/s^2",
         "quick stop deceleration (0x6085)");
  f.boolean("invert_left", p.invert_left, "left motor turns backward for a positive command");
  f.boolean("invert_right", p.invert_right, "right motor turns backward for a positive command");
  f.check(p.left_node_id != p.right_node_id, "right_node_id", "left and right node ids must differ");
  f.check(p.master_node_id != p.left_node_id && p.master_node_id != p.right_node_id, "master_node_id",
          "the master node id must differ from the drives'");
  f.check(p.drive_heartbeat_timeout_ms > p.master_heartbeat_ms, "drive_heartbeat_timeout_ms",
          "must exceed master_heartbeat_ms, or the drives stop between two heartbeats");
  f.check(p.drive_heartbeat_lost_ms > p.drive_heartbeat_ms, "drive_heartbeat_lost_ms",
          "must exceed drive_heartbeat_ms");
  f.check(p.feedback_stale_ms > p.tpdo_period_ms, "feedback_stale_ms", "must exceed tpdo_period_ms");
}

}  // namespace followd::hal
