#include "core/parallel.h"

#include <chrono>
#include <stdexcept>
#include <string>

namespace waggle::core {

namespace {
// How long a thread spins before it sleeps: longer than the serial part of a
// small run's tick, so back-to-back ticks hand over without a futex round
// trip (tens of microseconds on a virtual machine).
constexpr auto kSpinFor = std::chrono::microseconds(300);

void pause() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#else
  std::this_thread::yield();
#endif
}

// Spins while `busy()` holds, for at most kSpinFor; true when it stopped holding.
template <class Busy>
bool spin_while(Busy busy) {
  const auto until = std::chrono::steady_clock::now() + kSpinFor;
  for (;;) {
    for (int i = 0; i < 64; ++i) {
      if (!busy()) return true;
      pause();
    }
    if (std::chrono::steady_clock::now() >= until) return !busy();
  }
}
}  // namespace

WorkerPool::WorkerPool(int threads) {
  if (threads < 1) throw std::invalid_argument("WorkerPool: threads must be >= 1, got " + std::to_string(threads));
  errors_.resize(static_cast<std::size_t>(threads));
  workers_.reserve(static_cast<std::size_t>(threads - 1));
  for (int k = 1; k < threads; ++k) workers_.emplace_back([this, k] { work(k); });
}

WorkerPool::~WorkerPool() {
  stop_.store(true, std::memory_order_release);
  generation_.fetch_add(1, std::memory_order_acq_rel);
  generation_.notify_all();
  for (std::thread& t : workers_) t.join();
}

void WorkerPool::chunk(int k) {
  const auto t = static_cast<std::int64_t>(threads());
  const auto begin = static_cast<int>(static_cast<std::int64_t>(n_) * k / t);
  const auto end = static_cast<int>(static_cast<std::int64_t>(n_) * (k + 1) / t);
  try {
    if (begin < end) (*fn_)(begin, end);
  } catch (...) {
    errors_[static_cast<std::size_t>(k)] = std::current_exception();
  }
}

void WorkerPool::work(int k) {
  std::uint64_t seen = 0;
  for (;;) {
    spin_while([&] { return generation_.load(std::memory_order_acquire) == seen; });
    std::uint64_t g = generation_.load(std::memory_order_acquire);
    while (g == seen) {
      generation_.wait(seen, std::memory_order_acquire);
      g = generation_.load(std::memory_order_acquire);
    }
    seen = g;
    if (stop_.load(std::memory_order_acquire)) return;
    fm::detail::mode = math_;  // the caller's math, on this thread too
    chunk(k);
    if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) pending_.notify_one();
  }
}

void WorkerPool::run(int n, const std::function<void(int, int)>& fn) {
  if (workers_.empty()) {
    if (n > 0) fn(0, n);
    return;
  }
  fn_ = &fn;
  n_ = n;
  math_ = fm::mode();
  for (auto& e : errors_) e = nullptr;
  pending_.store(static_cast<int>(workers_.size()), std::memory_order_release);
  generation_.fetch_add(1, std::memory_order_acq_rel);
  generation_.notify_all();
  chunk(0);
  spin_while([&] { return pending_.load(std::memory_order_acquire) != 0; });
  int left = pending_.load(std::memory_order_acquire);
  while (left != 0) {
    pending_.wait(left, std::memory_order_acquire);
    left = pending_.load(std::memory_order_acquire);
  }
  fn_ = nullptr;
  for (auto& e : errors_) {
    if (e) std::rethrow_exception(e);
  }
}

}  // namespace waggle::core
