#pragma once
// Cores as tokens. An evaluation computes only while it holds one, so every search of a
// calibration can have its own thread: a search that waits for an evaluation another search is
// already computing (the same spec asked for at the same time: DIRECT's first points are the
// same for every moisture content), or that reads back a finished one, holds no core, and a
// third search computes meanwhile.
#include <algorithm>
#include <semaphore>

namespace calidem::calib {

class CoreSlots {
public:
  explicit CoreSlots(int cores) : free_(std::max(cores, 1)) {}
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
    ~Held() {
      if (held_) slots_.free_.release();
    }
    /// Waits for a free core (nothing if this one holds one already).
    void acquire() {
      if (held_) return;
      slots_.free_.acquire();
      held_ = true;
    }
    /// Gives the core back early.
    void release() {
      if (!held_) return;
      slots_.free_.release();
      held_ = false;
    }
    bool held() const { return held_; }

  private:
    CoreSlots& slots_;
    bool held_ = false;
  };

private:
  std::counting_semaphore<> free_;
};

} // namespace calidem::calib
