// A fixed team of threads that splits a loop over [0, n) into contiguous
// chunks, one per thread, and returns when every chunk is done. It is what
// `run.threads` uses inside one run: each tick's sense-and-decide phase is a
// loop over the robots whose iterations touch only their own robot, so which
// thread runs which robot never changes a result.
//
// The calling thread runs the first chunk itself; the other threads spin
// briefly on a generation counter, then sleep on it (std::atomic::wait), so a
// run that ticks every few microseconds does not pay a kernel wake-up per
// tick, and an idle team costs nothing. An exception thrown by any chunk is
// rethrown from run() (the first one, by chunk order), after every chunk has
// finished. Chunks run under the caller's core::fm math mode.
#pragma once

#include <atomic>
#include <cstdint>
#include <exception>
#include <functional>
#include <thread>
#include <vector>

#include "core/fmath.h"

namespace waggle::core {

class WorkerPool {
 public:
  // `threads` >= 1 threads in all, the caller's included.
  explicit WorkerPool(int threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int threads() const { return static_cast<int>(errors_.size()); }

  // Calls fn(begin, end) on disjoint chunks covering [0, n), chunk k on
  // thread k. Not reentrant: one run() at a time, from one thread.
  void run(int n, const std::function<void(int, int)>& fn);

 private:
  void work(int k);
  void chunk(int k);

  std::vector<std::thread> workers_;
  std::vector<std::exception_ptr> errors_;  // one per chunk
  const std::function<void(int, int)>* fn_ = nullptr;
  int n_ = 0;
  fm::Mode math_ = fm::Mode::kPortable;  // the caller's core::fm mode, handed to the threads
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<int> pending_{0};
  std::atomic<bool> stop_{false};
};

}  // namespace waggle::core
