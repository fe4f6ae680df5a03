// Progress and cancellation of long operations (the interrupter of OpenVDB's tools, in one function type).
//
// Threading contract: the library calls a ProgressFn from ONE thread only — the thread that called the long
// operation — never from a TBB worker, and never concurrently with itself. So a hook may write shared state
// (a terminal line, a counter) without locking. Parallel loops report through ProgressReporter, which counts
// work from every worker (atomically) and forwards to the hook only on the calling thread.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <functional>
#include <stdexcept>
#include <thread>

namespace ffd::kernel {

/// Progress and cancellation hook: called with the fraction done in [0,1]; return false to cancel (the
/// operation then throws Cancelled). May be empty. Called only from the thread that started the operation.
using ProgressFn = std::function<bool(double fraction)>;

/// Thrown by a long operation whose ProgressFn returned false.
class Cancelled : public std::runtime_error {
 public:
  Cancelled() : std::runtime_error("cancelled") {}
};

/// The one adapter between a parallel loop and a ProgressFn: `advance` may be called from any thread (TBB
/// workers included) and is lock-free; the hook runs only when `advance` is called on the thread that made the
/// reporter (one of TBB's participants is always that thread), so its calls are serial. The fraction reported
/// is offset + span * done / total, so several phases of one operation can share one hook.
class ProgressReporter {
 public:
  ProgressReporter(const ProgressFn& fn, std::size_t total, double offset = 0.0, double span = 1.0)
      : fn_(fn), total_(std::max<std::size_t>(total, 1)), offset_(offset), span_(span),
        caller_(std::this_thread::get_id()) {}

  /// Adds k units of work done. Thread-safe.
  void advance(std::size_t k) {
    const std::size_t done = done_.fetch_add(k, std::memory_order_relaxed) + k;
    if (fn_ && !cancelled() && std::this_thread::get_id() == caller_) {
      const double f = offset_ + span_ * std::min(1.0, double(done) / double(total_));
      if (!fn_(f)) cancelled_.store(true, std::memory_order_relaxed);
    }
  }
  /// Reports an exact fraction from the calling thread (between phases); ignored on other threads. Once the hook
  /// asked to cancel it is not called again.
  void report(double fraction) {
    if (fn_ && !cancelled() && std::this_thread::get_id() == caller_ && !fn_(fraction))
      cancelled_.store(true, std::memory_order_relaxed);
  }
  /// True once the hook asked to cancel. Thread-safe; workers poll it to stop early.
  bool cancelled() const { return cancelled_.load(std::memory_order_relaxed); }
  /// Throws Cancelled when the hook asked to cancel (call on the calling thread after the loop).
  void throw_if_cancelled() const {
    if (cancelled()) throw Cancelled();
  }

 private:
  const ProgressFn& fn_;
  std::size_t total_;
  double offset_, span_;
  std::thread::id caller_;
  std::atomic<std::size_t> done_{0};
  std::atomic<bool> cancelled_{false};
};

}  // namespace ffd::kernel
