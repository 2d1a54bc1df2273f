// The GetAvatar gate: N calls send at once, the next waits until one leaves, and a caller
// that gives up (cancelled, past its deadline) gets no slot. Synchronised on the gate's own
// state through atomics, with generous deadlines only as a safety net.
#include "service/transfer_gate.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

namespace headcast::service {
namespace {

TEST(TransferGate, TheThirdOfTwoSlotsWaitsUntilOneLeaves) {
  TransferGate gate(2);
  const auto never = [] { return false; };
  ASSERT_TRUE(gate.enter(never));
  ASSERT_TRUE(gate.enter(never));
  std::atomic<bool> entered{false}, asked{false};
  std::thread third([&] {
    entered = gate.enter([&] {
      asked = true;  // it is waiting: the gate asks whether to give up
      return false;
    });
  });
  while (!asked) std::this_thread::yield();
  EXPECT_FALSE(entered) << "a third call sent while two held the slots";
  gate.leave();
  third.join();
  EXPECT_TRUE(entered);
}

TEST(TransferGate, ACallerThatGivesUpGetsNoSlotAndTakesNone) {
  TransferGate gate(1);
  ASSERT_TRUE(gate.enter([] { return false; }));
  EXPECT_FALSE(gate.enter([] { return true; }));
  gate.leave();
  // The slot is free again, and only one: the refused caller did not take or leak one.
  EXPECT_TRUE(gate.enter([] { return false; }));
  EXPECT_FALSE(gate.enter([] { return true; }));
}

TEST(TransferGate, ZeroSlotsMeansNoLimit) {
  TransferGate gate(0);
  for (int i = 0; i < 100; ++i) EXPECT_TRUE(gate.enter([] { return true; }));
}

}  // namespace
}  // namespace headcast::service
