// Throughput of topex::rt::SpscRing against boost::lockfree::spsc_queue and a bounded
// mutex + condition_variable std::deque queue. The producer (the benchmark thread) is pinned
// to core 0 and the consumer to core 1; run under `taskset -c 0,1`.
//
// Each iteration moves kBatch items and ends when the consumer has received all of them, so
// the rate counts delivered items, not items parked in the buffer. Every queue moves one item
// per call, copied in from the producer's local and out into the consumer's, through its own
// documented per-item API. On this shared VM the rate of all three swings several-fold with
// where the host runs the two vCPUs, so compare them in one run with
// --benchmark_enable_random_interleaving=true (bench/micro.sh does), which spreads every
// queue's repetitions over the same minutes.

#include "topex_rt/spsc_ring.hpp"

#include <benchmark/benchmark.h>
#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <boost/lockfree/spsc_queue.hpp>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <mutex>
#include <thread>
#include <type_traits>

namespace {

constexpr std::int64_t kBatch = 1 << 20;

struct Msg64 {
  std::int64_t seq;
  std::int64_t payload[7];
};
static_assert(sizeof(Msg64) == 64);

template <typename T>
T make_item(std::int64_t i) {
  if constexpr (std::is_same_v<T, Msg64>) {
    return Msg64{i, {i, i, i, i, i, i, i}};
  } else {
    return T(i);
  }
}
std::int64_t seq_of(std::int64_t v) { return v; }
std::int64_t seq_of(const Msg64& m) { return m.seq; }

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

// Pins the calling thread to one core; false (and a one-time note on stderr) if refused.
bool pin_to_core(int core) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(core, &set);
  const bool ok = pthread_setaffinity_np(pthread_self(), sizeof(set), &set) == 0;
  static std::atomic<bool> warned{false};
  if (!ok && !warned.exchange(true)) {
    std::fprintf(stderr, "bench_spsc_ring: pinning to core %d failed; threads float\n", core);
  }
  return ok;
}

// ---- the three queues behind one interface ----------------------------------------------

template <typename T>
struct Ours {
  explicit Ours(std::size_t capacity) : q(capacity) {}
  bool push(const T& v) noexcept { return q.try_push(v); }
  bool pop(T& v) noexcept { return q.try_pop(v); }
  topex::rt::SpscRing<T> q;
};

template <typename T>
struct Boost {
  // Boost keeps one slack slot: capacity + 1 gives the same number of usable slots.
  explicit Boost(std::size_t capacity) : q(capacity + 1) {}
  bool push(const T& v) noexcept { return q.push(v); }
  bool pop(T& v) noexcept { return q.pop(v); }
  boost::lockfree::spsc_queue<T> q;
};

template <typename T>
struct MutexDeque {
  explicit MutexDeque(std::size_t capacity) : cap(capacity) {}
  bool push(const T& v) {
    std::unique_lock lock(m);
    not_full.wait(lock, [&] { return d.size() < cap; });
    d.push_back(v);
    lock.unlock();
    not_empty.notify_one();
    return true;
  }
  bool pop(T& v) {
    std::unique_lock lock(m);
    not_empty.wait(lock, [&] { return !d.empty(); });
    v = d.front();
    d.pop_front();
    lock.unlock();
    not_full.notify_one();
    return true;
  }
  std::size_t cap;
  std::mutex m;
  std::condition_variable not_empty;
  std::condition_variable not_full;
  std::deque<T> d;
};

// ---- the benchmark ----------------------------------------------------------------------

template <template <typename> class Queue, typename T>
void BM_Transfer(benchmark::State& state) {
  using Q = Queue<T>;
  const auto capacity = static_cast<std::size_t>(state.range(0));
  Q queue(capacity);

  cpu_set_t original;
  pthread_getaffinity_np(pthread_self(), sizeof(original), &original);
  const bool producer_pinned = pin_to_core(0);
  std::atomic<bool> consumer_pinned{false};
  std::atomic<std::int64_t> batches_done{0};
  std::atomic<std::int64_t> order_errors{0};
  const std::int64_t batches = static_cast<std::int64_t>(state.max_iterations);

  std::thread consumer([&] {
    consumer_pinned = pin_to_core(1);
    T v = make_item<T>(0);
    std::int64_t expected = 0;
    std::int64_t errors = 0;
    for (std::int64_t b = 0; b < batches; ++b) {
      for (std::int64_t i = 0; i < kBatch; ++i) {
        while (!queue.pop(v)) {
          cpu_relax();
        }
        errors += seq_of(v) != expected++;
      }
      batches_done.store(b + 1, std::memory_order_release);
    }
    order_errors = errors;
  });

  std::int64_t seq = 0;
  std::int64_t batch = 0;
  for (auto _ : state) {
    for (std::int64_t i = 0; i < kBatch; ++i) {
      const T item = make_item<T>(seq++);
      while (!queue.push(item)) {
        cpu_relax();
      }
    }
    ++batch;
    while (batches_done.load(std::memory_order_acquire) < batch) {
      cpu_relax();
    }
  }
  consumer.join();
  pthread_setaffinity_np(pthread_self(), sizeof(original), &original);

  if (order_errors.load() != 0) {
    state.SkipWithError("consumer saw items out of order");
  }
  state.SetItemsProcessed(state.iterations() * kBatch);
  state.counters["pinned"] = (producer_pinned && consumer_pinned.load()) ? 1.0 : 0.0;
  state.counters["item_bytes"] = static_cast<double>(sizeof(T));
}

#define TOPEX_RING_BENCH(queue, type)                        \
  BENCHMARK_TEMPLATE(BM_Transfer, queue, type)               \
      ->Arg(1024)                                            \
      ->Arg(65536)                                           \
      ->UseRealTime()                                        \
      ->Unit(benchmark::kMillisecond)

TOPEX_RING_BENCH(Ours, std::int64_t);
TOPEX_RING_BENCH(Boost, std::int64_t);
TOPEX_RING_BENCH(MutexDeque, std::int64_t);
TOPEX_RING_BENCH(Ours, Msg64);
TOPEX_RING_BENCH(Boost, Msg64);
TOPEX_RING_BENCH(MutexDeque, Msg64);

}  // namespace

BENCHMARK_MAIN();
