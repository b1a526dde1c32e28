#pragma once
// Cores as tokens. An evaluation computes only while it holds one, so every search of a
// calibration can have its own thread: a search that waits for an evaluation another search is
// already computing (the same spec asked for at the same time: DIRECT's first points are the
// same for every moisture content) lends its core to a third search instead of idling it.
#include <algorithm>
#include <semaphore>

namespace calidem::calib {

class CoreSlots {
public:
  explicit CoreSlots(int cores) : free_(std::max(cores, 1)) {}
  CoreSlots(const CoreSlots&) = delete;
  CoreSlots& operator=(const CoreSlots&) = delete;

  /// One core, held from construction (waiting for a free one) to destruction.
  class Held {
  public:
    explicit Held(CoreSlots& slots) : slots_(slots) { slots_.free_.acquire(); }
    Held(const Held&) = delete;
    Held& operator=(const Held&) = delete;
    ~Held() {
      if (held_) slots_.free_.release();
    }
    /// Gives the core back while this evaluation waits for something other than a core.
    void lend() {
      if (!held_) return;
      slots_.free_.release();
      held_ = false;
    }
    /// Waits for a core again, before computing.
    void take_back() {
      if (held_) return;
      slots_.free_.acquire();
      held_ = true;
    }
    bool held() const { return held_; }

  private:
    CoreSlots& slots_;
    bool held_ = true;
  };

private:
  std::counting_semaphore<> free_;
};

} // namespace calidem::calib
