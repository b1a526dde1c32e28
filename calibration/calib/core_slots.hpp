#pragma once
// Cores as tokens. An evaluation computes only while it holds one, so every search of a
// calibration can have its own thread: a search that waits for an evaluation another search is
// already computing (the same spec asked for at the same time: DIRECT's first points are the
// same for every moisture content), or that reads back a finished one, holds no core, and a
// third search computes meanwhile. A computing evaluation may also borrow the cores nobody holds
// for more threads of its own, and gives them back as soon as another evaluation waits for one:
// the results do not depend on the thread count, so the idle core at a calibration's tail (one
// search left, or one moisture content of a joint evaluation) works too.
//
// An evaluation that resumes a run cut off earlier takes the next free core before any new one:
// otherwise each restart of a long calibration could start new runs while the cut-off ones wait,
// and half-done runs (and their checkpoints) would pile up from one restart to the next.
#include <algorithm>
#include <condition_variable>
#include <mutex>

namespace calidem::calib {

class CoreSlots {
public:
  explicit CoreSlots(int cores) : cores_(std::max(cores, 1)), free_(cores_) {}
  CoreSlots(const CoreSlots&) = delete;
  CoreSlots& operator=(const CoreSlots&) = delete;

  /// Whether a waiting evaluation resumes a cut-off run (served first) or starts a new one.
  enum class Turn { new_run, resumed_run };

  /// One core, held from acquire() (or construction, waiting for a free one) to destruction.
  class Held {
  public:
    explicit Held(CoreSlots& slots, bool acquire_now = true) : slots_(slots) {
      if (acquire_now) acquire();
    }
    Held(const Held&) = delete;
    Held& operator=(const Held&) = delete;
    ~Held() { release(); }
    /// Waits for a free core (nothing if this one holds one already); resumed runs go first.
    void acquire(Turn turn = Turn::new_run) {
      if (held_) return;
      std::unique_lock<std::mutex> lock(slots_.mutex_);
      const bool first = turn == Turn::resumed_run;
      ++slots_.waiting_;
      if (first) ++slots_.waiting_resumed_;
      slots_.freed_.wait(lock, [&] { return slots_.free_ > 0 && (first || slots_.waiting_resumed_ == 0); });
      --slots_.free_;
      --slots_.waiting_;
      if (first) --slots_.waiting_resumed_;
      held_ = true;
    }
    /// Gives the core back early, with any borrowed ones.
    void release() {
      give_back_borrowed();
      if (!held_) return;
      slots_.put_back(1);
      held_ = false;
    }
    bool held() const { return held_; }
    /// Takes a free core without waiting; false if none is free (or this one holds one).
    bool try_acquire() {
      if (held_) return false;
      const std::lock_guard<std::mutex> lock(slots_.mutex_);
      if (slots_.free_ == 0) return false;
      --slots_.free_;
      held_ = true;
      return true;
    }

    /// For an evaluation that holds its core, called now and then while it computes: gives the
    /// borrowed cores back if another evaluation waits for one, else borrows the free ones.
    /// Returns the cores to compute on now (1 + borrowed; 1 while none is held).
    int rebalance() {
      if (!held_) return 1;
      std::unique_lock<std::mutex> lock(slots_.mutex_);
      if (slots_.waiting_ > 0) {
        lock.unlock();
        give_back_borrowed();
      } else {
        for (; 1 + borrowed_ < slots_.cores_ && slots_.free_ > 0; ++borrowed_) --slots_.free_;
      }
      return 1 + borrowed_;
    }
    void give_back_borrowed() {
      if (borrowed_ == 0) return;
      slots_.put_back(borrowed_);
      borrowed_ = 0;
    }
    int borrowed() const { return borrowed_; }

  private:
    CoreSlots& slots_;
    bool held_ = false;
    int borrowed_ = 0;
  };

  /// Evaluations waiting for a core now.
  int waiting() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return waiting_;
  }

private:
  void put_back(int cores) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      free_ += cores;
    }
    freed_.notify_all();
  }

  const int cores_;
  mutable std::mutex mutex_;
  std::condition_variable freed_;
  int free_;                // cores nobody holds
  int waiting_ = 0;         // evaluations blocked in acquire()
  int waiting_resumed_ = 0; // of them, those that resume a cut-off run
};

} // namespace calidem::calib
