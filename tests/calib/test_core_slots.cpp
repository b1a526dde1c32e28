// Cores as tokens (calibration/calib/core_slots.hpp): a run that resumes is served before new
// runs that have waited longer, and a held core is not handed out twice.
#include "calibration/calib/core_slots.hpp"

#include <doctest/doctest.h>

#include <chrono>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

using calidem::calib::CoreSlots;

namespace {
void wait_for_waiters(const CoreSlots& slots, int n) {
  while (slots.waiting() < n) std::this_thread::sleep_for(std::chrono::milliseconds(1));
}
} // namespace

TEST_CASE("core slots: a resumed run gets the next free core before new runs that came first") {
  CoreSlots slots(1);
  CoreSlots::Held mine(slots);
  std::mutex order_mutex;
  std::vector<std::string> order;
  const auto wait_and_note = [&](CoreSlots::Turn turn, std::string name) {
    CoreSlots::Held core(slots, false);
    core.acquire(turn);
    const std::lock_guard<std::mutex> lock(order_mutex);
    order.push_back(std::move(name));
  };
  // Four new runs wait first, then one that resumes; by chance alone it would be first 1 in 5.
  std::vector<std::thread> waiters;
  for (int k = 0; k < 4; ++k) {
    waiters.emplace_back(wait_and_note, CoreSlots::Turn::new_run, "new " + std::to_string(k));
    wait_for_waiters(slots, k + 1);
  }
  waiters.emplace_back(wait_and_note, CoreSlots::Turn::resumed_run, "resumed");
  wait_for_waiters(slots, 5);
  mine.release();
  for (auto& t : waiters) t.join();
  REQUIRE(order.size() == 5);
  CHECK(order[0] == "resumed");
  CHECK(slots.waiting() == 0);
}

TEST_CASE("core slots: a held core is not handed out again, and borrowed cores go back when one is wanted") {
  CoreSlots slots(2);
  CoreSlots::Held a(slots);
  CHECK(a.try_acquire() == false); // already holds one
  CHECK(a.rebalance() == 2);       // borrows the idle core
  CoreSlots::Held b(slots, false);
  CHECK_FALSE(b.try_acquire()); // lent out
  std::thread waiter([&] { b.acquire(); });
  wait_for_waiters(slots, 1);
  CHECK(a.rebalance() == 1); // someone waits: the borrowed core goes back
  waiter.join();
  CHECK(b.held());
  CHECK(a.borrowed() == 0);
  b.release();
  CHECK(b.try_acquire());
}
