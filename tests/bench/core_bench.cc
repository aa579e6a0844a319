// Hold-model benchmark of the event kernel: with n events pending, each
// operation pops the earliest event, runs it, and the event schedules one new
// event a random increment later, so the queue size stays n. Reported as
// items (events) per second. Two baselines in the same binary:
//   * std::priority_queue of std::function events (a common hand-rolled kernel);
//   * a std::multimap keyed by (time, uid) (ns-3's default MapScheduler).
// BM_QueueHold runs the same model on the bare future-event sets (no payloads):
// the EventQueue the simulator uses (a timing wheel over radix heaps), against
// the RadixQueue alone and the 4-ary HeapQueue, which it used before.

#include <benchmark/benchmark.h>

#include <cstdint>
#include <functional>
#include <map>
#include <queue>
#include <utility>
#include <vector>

#include "core/event_queue.h"
#include "core/heap_queue.h"
#include "core/radix_queue.h"
#include "core/rng.h"
#include "core/simulator.h"

namespace {

using waggle::core::EventClass;
using waggle::core::Rng;
using waggle::core::Simulator;
using waggle::core::Time;

// Increments uniform in [0, 2 * kMeanNs): the classic hold distribution.
constexpr std::uint64_t kMeanNs = 1'000'000;

struct HoldCtx {
  Simulator* sim;
  Rng* rng;
};
struct HoldEvent {
  HoldCtx* ctx;
  void operator()() const {
    ctx->sim->schedule_in(Time::ns(static_cast<std::int64_t>(ctx->rng->below(2 * kMeanNs))),
                          EventClass::kTick, HoldEvent{ctx});
  }
};

void BM_HoldWaggle(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  Simulator sim;
  sim.reserve(n + 1);
  Rng rng(1, "bench.hold");
  HoldCtx ctx{&sim, &rng};
  for (std::size_t i = 0; i < n; ++i) {
    sim.schedule_at(Time::ns(static_cast<std::int64_t>(rng.below(2 * kMeanNs))), EventClass::kTick,
                    HoldEvent{&ctx});
  }
  // Warm up into the steady state of the hold model.
  for (std::size_t i = 0; i < 2 * n; ++i) sim.step();
  for (auto _ : state) sim.step();
  state.SetItemsProcessed(state.iterations());
}

struct PqEvent {
  std::int64_t time;
  std::uint64_t uid;
  std::function<void()> fn;
};
struct PqLater {
  bool operator()(const PqEvent& a, const PqEvent& b) const {
    return a.time != b.time ? a.time > b.time : a.uid > b.uid;
  }
};

void BM_HoldPriorityQueueStdFunction(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  std::priority_queue<PqEvent, std::vector<PqEvent>, PqLater> pq;
  Rng rng(1, "bench.hold");
  std::int64_t now = 0;
  std::uint64_t uid = 0;
  std::function<void()> body;
  auto* pqp = &pq;
  auto* nowp = &now;
  auto* uidp = &uid;
  auto* rngp = &rng;
  auto* bodyp = &body;
  body = [pqp, nowp, uidp, rngp, bodyp] {
    pqp->push(
        PqEvent{*nowp + static_cast<std::int64_t>(rngp->below(2 * kMeanNs)), (*uidp)++, *bodyp});
  };
  for (std::size_t i = 0; i < n; ++i)
    pq.push(PqEvent{static_cast<std::int64_t>(rng.below(2 * kMeanNs)), uid++, body});
  auto step = [&] {
    PqEvent e = std::move(const_cast<PqEvent&>(pq.top()));
    pq.pop();
    now = e.time;
    e.fn();
  };
  for (std::size_t i = 0; i < 2 * n; ++i) step();
  for (auto _ : state) step();
  state.SetItemsProcessed(state.iterations());
}

void BM_HoldMultimap(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  using Key = std::pair<std::int64_t, std::uint64_t>;
  std::multimap<Key, std::function<void()>> events;
  Rng rng(1, "bench.hold");
  std::int64_t now = 0;
  std::uint64_t uid = 0;
  std::function<void()> body;
  auto* ev = &events;
  auto* nowp = &now;
  auto* uidp = &uid;
  auto* rngp = &rng;
  auto* bodyp = &body;
  body = [ev, nowp, uidp, rngp, bodyp] {
    ev->emplace(Key{*nowp + static_cast<std::int64_t>(rngp->below(2 * kMeanNs)), (*uidp)++},
                *bodyp);
  };
  for (std::size_t i = 0; i < n; ++i)
    events.emplace(Key{static_cast<std::int64_t>(rng.below(2 * kMeanNs)), uid++}, body);
  auto step = [&] {
    auto it = events.begin();
    now = it->first.first;
    std::function<void()> fn = std::move(it->second);
    events.erase(it);
    fn();
  };
  for (std::size_t i = 0; i < 2 * n; ++i) step();
  for (auto _ : state) step();
  state.SetItemsProcessed(state.iterations());
}

// Bare-queue hold: pop the minimum, push it back a random increment later.
template <class Queue>
waggle::core::QueueEntry pop_min(Queue& q) {
  if constexpr (requires { q.top_time(); }) {
    return q.pop();
  } else {
    const waggle::core::QueueEntry e = q.top();
    q.pop();
    return e;
  }
}

template <class Queue>
void BM_QueueHold(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  Queue q;
  Rng rng(1, "bench.hold");
  std::uint64_t seq = 0;
  for (std::size_t i = 0; i < n; ++i)
    q.push({static_cast<std::int64_t>(rng.below(2 * kMeanNs)), seq++ << 24});
  auto hold = [&] {
    const waggle::core::QueueEntry e = pop_min(q);
    q.push({e.time_ns + static_cast<std::int64_t>(rng.below(2 * kMeanNs)), seq++ << 24});
  };
  for (std::size_t i = 0; i < 2 * n; ++i) hold();
  for (auto _ : state) hold();
  state.SetItemsProcessed(state.iterations());
}

}  // namespace

BENCHMARK_TEMPLATE(BM_QueueHold, waggle::core::EventQueue)
    ->Arg(1'000)
    ->Arg(100'000)
    ->Arg(1'000'000);
BENCHMARK_TEMPLATE(BM_QueueHold, waggle::core::RadixQueue)
    ->Arg(1'000)
    ->Arg(100'000)
    ->Arg(1'000'000);
BENCHMARK_TEMPLATE(BM_QueueHold, waggle::core::HeapQueue)->Arg(1'000)->Arg(100'000)->Arg(1'000'000);
BENCHMARK(BM_HoldWaggle)->Arg(1'000)->Arg(100'000)->Arg(1'000'000);
BENCHMARK(BM_HoldPriorityQueueStdFunction)->Arg(1'000)->Arg(100'000)->Arg(1'000'000);
BENCHMARK(BM_HoldMultimap)->Arg(1'000)->Arg(100'000)->Arg(1'000'000);
