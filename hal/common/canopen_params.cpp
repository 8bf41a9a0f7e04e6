// SPDX-License-Identifier: Apache-2.0
#include "hal/params.hpp"

namespace followd::hal {

void describe(core::FieldVisitor& f, CanopenParams& p) {
  f.text("interface", p.interface, "SocketCAN interface name", true);
  f.integer("left_node_id", p.left_node_id, {1, 127}, "1", "CANopen node id of the left drive");
  f.integer("right_node_id", p.right_node_id, {1, 127}, "1", "CANopen node id of the right drive");
  f.check(p.left_node_id != p.right_node_id, "right_node_id", "left and right node ids must differ");
}

}  // namespace followd::hal
