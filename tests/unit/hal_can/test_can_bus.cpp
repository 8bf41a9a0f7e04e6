// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <thread>

#include "hal/sim/can_bus.hpp"
#include "hal/sim/can_bus_gate.hpp"

using namespace followd::hal;
using std::chrono::milliseconds;

TEST(CanBus, frames_reach_every_other_endpoint_but_not_the_sender) {
  sim::CanBus bus;
  auto a = bus.attach();
  auto b = bus.attach();
  auto c = bus.attach();
  can::Frame f;
  f.id = 0x123;
  f.len = 1;
  f.data[0] = 42;
  ASSERT_EQ(a->send(f), Status::kOk);
  can::Frame got;
  ASSERT_EQ(b->receive(got, milliseconds(10)), Status::kOk);
  EXPECT_EQ(got.id, 0x123U);
  ASSERT_EQ(c->receive(got, milliseconds(10)), Status::kOk);
  EXPECT_EQ(a->receive(got, milliseconds(0)), Status::kTimeout);
}

TEST(CanBus, receive_waits_for_a_frame_from_another_thread) {
  sim::CanBus bus;
  auto a = bus.attach();
  auto b = bus.attach();
  std::thread t([&] {
    std::this_thread::sleep_for(milliseconds(5));
    can::Frame f;
    f.id = 0x200;
    (void)a->send(f);
  });
  can::Frame got;
  EXPECT_EQ(b->receive(got, milliseconds(2000)), Status::kOk);
  t.join();
}

TEST(CanBus, full_queue_drops_and_counts) {
  sim::CanBus bus;
  auto a = bus.attach();
  auto b = bus.attach();
  can::Frame f;
  for (int i = 0; i < 600; ++i) ASSERT_EQ(a->send(f), Status::kOk);
  // The receive queue holds 512 frames: 88 of 600 are dropped.
  EXPECT_EQ(bus.dropped(), 88U);
}

TEST(CanBusGate, cut_directions_drop_frames) {
  sim::CanBus bus;
  auto a = bus.attach();
  auto b = bus.attach();
  sim::CanBusGate gate(*a);
  can::Frame f;
  can::Frame got;
  gate.cut_transmit(true);
  ASSERT_EQ(gate.send(f), Status::kOk);
  EXPECT_EQ(b->receive(got, milliseconds(0)), Status::kTimeout);
  gate.cut_transmit(false);
  gate.cut_receive(true);
  ASSERT_EQ(b->send(f), Status::kOk);
  EXPECT_EQ(gate.receive(got, milliseconds(5)), Status::kTimeout);
  gate.cut_receive(false);
  ASSERT_EQ(b->send(f), Status::kOk);
  EXPECT_EQ(gate.receive(got, milliseconds(5)), Status::kOk);
}
