#pragma once
// Cores as tokens. An evaluation computes only while it holds one, so every search of a
// calibration can have its own thread: a search that waits for an evaluation another search is
// already computing (the same spec asked for at the same time: DIRECT's first points are the
// same for every moisture content), or that reads back a finished one, holds no core, and a
// third search computes meanwhile. A computing evaluation may also borrow the cores nobody holds
// for more threads of its own, and gives them back as soon as another evaluation waits for one:
// the results do not depend on the thread count, so the idle core at a calibration's tail (one
// search left, or one moisture content of a joint evaluation) works too.
#include <algorithm>
#include <atomic>
#include <semaphore>

namespace calidem::calib {

class CoreSlots {
public:
  explicit CoreSlots(int cores) : cores_(std::max(cores, 1)), free_(cores_) {}
  CoreSlots(const CoreSlots&) = delete;
  CoreSlots& operator=(const CoreSlots&) = delete;

  /// One core, held from acquire() (or construction, waiting for a free one) to destruction.
  class Held {
  public:
    explicit Held(CoreSlots& slots, bool acquire_now = true) : slots_(slots) {
      if (acquire_now) acquire();
    }
    Held(const Held&) = delete;
    Held& operator=(const Held&) = delete;
    ~Held() { release(); }
    /// Waits for a free core (nothing if this one holds one already).
    void acquire() {
      if (held_) return;
      ++slots_.waiting_;
      slots_.free_.acquire();
      --slots_.waiting_;
      held_ = true;
    }
    /// Gives the core back early, with any borrowed ones.
    void release() {
      give_back_borrowed();
      if (!held_) return;
      slots_.free_.release();
      held_ = false;
    }
    bool held() const { return held_; }
    /// Takes a free core without waiting; false if none is free (or this one holds one).
    bool try_acquire() {
      if (held_ || !slots_.free_.try_acquire()) return false;
      held_ = true;
      return true;
    }

    /// For an evaluation that holds its core, called now and then while it computes: gives the
    /// borrowed cores back if another evaluation waits for one, else borrows the free ones.
    /// Returns the cores to compute on now (1 + borrowed; 1 while none is held).
    int rebalance() {
      if (!held_) return 1;
      if (slots_.waiting_.load() > 0)
        give_back_borrowed();
      else
        while (1 + borrowed_ < slots_.cores_ && slots_.free_.try_acquire()) ++borrowed_;
      return 1 + borrowed_;
    }
    void give_back_borrowed() {
      for (; borrowed_ > 0; --borrowed_) slots_.free_.release();
    }
    int borrowed() const { return borrowed_; }

  private:
    CoreSlots& slots_;
    bool held_ = false;
    int borrowed_ = 0;
  };

private:
  const int cores_;
  std::counting_semaphore<> free_;
  std::atomic<int> waiting_{0}; // evaluations blocked in acquire()
};

} // namespace calidem::calib
