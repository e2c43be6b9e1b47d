// LatencyHistogram: bucket layout, quantiles against a sorted-vector reference within the
// stated relative error, merge, and snapshots taken while the writer runs.

#include "topex_rt/latency_histogram.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <random>
#include <thread>
#include <vector>

namespace topex::rt {
namespace {

using Layout = HistogramLayout;
using std::chrono::nanoseconds;

static_assert(noexcept(std::declval<LatencyHistogram&>().record(std::declval<nanoseconds>())));
static_assert(noexcept(std::declval<const LatencyHistogram&>().snapshot()));
static_assert(Layout::kBuckets == 800);
static_assert(Layout::kRangeLimit > 10'000'000'000ull, "covers 10 s");

TEST(HistogramLayout, BucketsAreContiguousAndNarrow) {
  EXPECT_EQ(Layout::lower_bound(0), 0u);
  for (std::size_t i = 0; i < Layout::kBuckets; ++i) {
    const std::uint64_t lo = Layout::lower_bound(i);
    const std::uint64_t hi = Layout::upper_bound(i);
    ASSERT_LT(lo, hi) << "bucket " << i;
    EXPECT_EQ(Layout::bucket_of(lo), i);
    EXPECT_EQ(Layout::bucket_of(hi - 1), i);
    if (i + 1 < Layout::kBuckets) {
      EXPECT_EQ(Layout::bucket_of(hi), i + 1);
    }
    if (lo >= Layout::kLinearLimit) {
      // Width over lower bound at most 1/32: the basis of the 1/64 error after midpoints.
      EXPECT_LE(static_cast<double>(hi - lo) / static_cast<double>(lo),
                2.0 * Layout::kMaxRelativeError + 1e-12)
          << "bucket " << i;
    }
  }
  EXPECT_EQ(Layout::bucket_of(Layout::kRangeLimit), Layout::kBuckets - 1);
  EXPECT_EQ(Layout::bucket_of(~std::uint64_t{0}), Layout::kBuckets - 1);
}

TEST(LatencyHistogram, EmptySnapshotIsZero) {
  const LatencyHistogram h;
  const HistogramSnapshot s = h.snapshot();
  EXPECT_EQ(s.count(), 0u);
  EXPECT_EQ(s.p50(), nanoseconds(0));
  EXPECT_EQ(s.max(), nanoseconds(0));
  EXPECT_EQ(s.min(), nanoseconds(0));
  EXPECT_EQ(s.mean_ns(), 0.0);
}

TEST(LatencyHistogram, ExactStatistics) {
  LatencyHistogram h;
  h.record(nanoseconds(3'000));
  h.record(nanoseconds(5'000));
  h.record(nanoseconds(-7));  // counts as 0
  h.record(nanoseconds(40'000'000'000));  // beyond the range: last bucket, exact max
  const HistogramSnapshot s = h.snapshot();
  EXPECT_EQ(s.count(), 4u);
  EXPECT_EQ(s.min(), nanoseconds(0));
  EXPECT_EQ(s.max(), nanoseconds(40'000'000'000));
  EXPECT_DOUBLE_EQ(s.mean_ns(), (3'000.0 + 5'000.0 + 40'000'000'000.0) / 4.0);
  EXPECT_EQ(s.quantile(1.0), nanoseconds(40'000'000'000));
  EXPECT_EQ(s.quantile(0.0), nanoseconds(0));
  EXPECT_EQ(s.bucket(Layout::kBuckets - 1), 1u);
}

// Reference: the ceil(q * n)-th smallest sample, as the snapshot defines a quantile.
std::uint64_t reference_quantile(const std::vector<std::uint64_t>& sorted, double q) {
  const auto n = static_cast<double>(sorted.size());
  const auto rank = std::clamp<std::size_t>(static_cast<std::size_t>(std::ceil(q * n)), 1,
                                            sorted.size());
  return sorted[rank - 1];
}

void expect_quantiles_match(const std::vector<std::uint64_t>& values) {
  LatencyHistogram h;
  for (const std::uint64_t v : values) {
    h.record_ns(v);
  }
  std::vector<std::uint64_t> sorted = values;
  std::sort(sorted.begin(), sorted.end());
  const HistogramSnapshot s = h.snapshot();
  ASSERT_EQ(s.count(), values.size());
  for (const double q : {0.0, 0.001, 0.1, 0.25, 0.5, 0.75, 0.9, 0.99, 0.999, 1.0}) {
    const auto ref = static_cast<double>(reference_quantile(sorted, q));
    const auto est = static_cast<double>(s.quantile(q).count());
    EXPECT_LE(std::abs(est - ref), ref * Layout::kMaxRelativeError + 1e-9)
        << "q=" << q << " reference " << ref << " estimate " << est;
  }
  EXPECT_EQ(s.max().count(), static_cast<std::int64_t>(sorted.back()));
  EXPECT_EQ(s.min().count(), static_cast<std::int64_t>(sorted.front()));
}

TEST(LatencyHistogram, QuantilesWithinRelativeErrorLogUniform) {
  // 1 µs to 10 s, uniform in log: every octave of the layout gets samples.
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> exponent(std::log(1'100.0), std::log(1e10));
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<std::uint64_t> values(20'000 + 7'919 * trial);
    for (auto& v : values) {
      v = static_cast<std::uint64_t>(std::exp(exponent(rng)));
    }
    expect_quantiles_match(values);
  }
}

TEST(LatencyHistogram, QuantilesWithinRelativeErrorNarrowDistribution) {
  // A realistic stage: 2 ms ± jitter with a tail. Many samples share few buckets.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> body(2e6, 1e5);
  std::exponential_distribution<double> tail(1.0 / 5e5);
  std::vector<std::uint64_t> values(50'000);
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double v = (i % 50 == 0) ? 2e6 + tail(rng) : body(rng);
    values[i] = static_cast<std::uint64_t>(std::max(1'200.0, v));
  }
  expect_quantiles_match(values);
}

TEST(LatencyHistogram, MergeEqualsRecordingEverything) {
  std::mt19937_64 rng(99);
  std::uniform_int_distribution<std::uint64_t> d(1'000, 50'000'000);
  LatencyHistogram a;
  LatencyHistogram b;
  LatencyHistogram all;
  for (int i = 0; i < 10'000; ++i) {
    const std::uint64_t v = d(rng);
    (i % 3 == 0 ? a : b).record_ns(v);
    all.record_ns(v);
  }
  HistogramSnapshot merged = a.snapshot();
  merged.merge(b.snapshot());
  const HistogramSnapshot ref = all.snapshot();
  EXPECT_EQ(merged.count(), ref.count());
  EXPECT_EQ(merged.min(), ref.min());
  EXPECT_EQ(merged.max(), ref.max());
  EXPECT_DOUBLE_EQ(merged.mean_ns(), ref.mean_ns());
  for (std::size_t i = 0; i < Layout::kBuckets; ++i) {
    ASSERT_EQ(merged.bucket(i), ref.bucket(i)) << "bucket " << i;
  }
  EXPECT_EQ(merged.p99(), ref.p99());
  HistogramSnapshot empty;
  empty.merge(ref);
  EXPECT_EQ(empty.p50(), ref.p50());
}

// One writer records values in [lo, hi] while a reader snapshots; no snapshot may see fewer
// samples than the previous one in any bucket, or statistics outside [lo, hi].
TEST(LatencyHistogramConcurrent, SnapshotsAreMonotonicAndConsistent) {
  constexpr std::uint64_t kLo = 10'000;
  constexpr std::uint64_t kHi = 900'000;
  constexpr std::uint64_t kN = 2'000'000;
  LatencyHistogram h;
  std::atomic<bool> done{false};
  std::uint64_t snapshots = 0;
  std::uint64_t violations = 0;
  std::thread reader([&] {
    HistogramSnapshot prev;
    HistogramSnapshot cur;
    while (!done.load(std::memory_order_acquire)) {
      h.snapshot_into(cur);
      ++snapshots;
      bool bad = cur.count() < prev.count() || cur.count() > kN;
      for (std::size_t i = 0; i < Layout::kBuckets && !bad; ++i) {
        bad = cur.bucket(i) < prev.bucket(i);
      }
      if (cur.count() > 0) {
        const auto in_range = [](nanoseconds v) {
          return v.count() >= static_cast<std::int64_t>(kLo) &&
                 v.count() <= static_cast<std::int64_t>(kHi);
        };
        bad = bad || !in_range(cur.min()) || !in_range(cur.max()) || !in_range(cur.p50()) ||
              !in_range(cur.p99()) || cur.mean_ns() < static_cast<double>(kLo) ||
              cur.mean_ns() > static_cast<double>(kHi) || cur.p50() > cur.p99();
      }
      violations += bad ? 1 : 0;
      prev = cur;
    }
  });
  std::mt19937_64 rng(1);
  std::uniform_int_distribution<std::uint64_t> d(kLo, kHi);
  for (std::uint64_t i = 0; i < kN; ++i) {
    h.record_ns(d(rng));
    if ((i & 1023) == 0) {
      std::this_thread::yield();  // let the reader interleave on a busy 2-core machine
    }
  }
  done.store(true, std::memory_order_release);
  reader.join();
  EXPECT_EQ(violations, 0u);
  EXPECT_GT(snapshots, 0u);
  EXPECT_EQ(h.snapshot().count(), kN);
}

}  // namespace
}  // namespace topex::rt
