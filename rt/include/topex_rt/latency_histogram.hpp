// Fixed-memory latency histogram for service times and message ages of the real-time stages
// (DESIGN.md, "Deadline monitoring"). One stage thread records; any thread takes snapshots.
#pragma once

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

namespace topex::rt {

/// Log-linear bucket layout in nanoseconds, as in HdrHistogram.
///
/// Every octave [2^k, 2^(k+1)) ns with k in [kFirstOctave, kLastOctave] is split into
/// kSubBuckets equal buckets, each 2^k / kSubBuckets wide. Below 2^kFirstOctave ns (1.024 µs)
/// the buckets are linear with the width of the first octave's (32 ns). The layout therefore
/// covers [0, 2^(kLastOctave+1)) = [0, 17.2 s); longer values land in the last bucket (max()
/// stays exact).
///
/// Error: a quantile is reported as the midpoint of its bucket, clamped to [min, max] (the
/// smallest and largest samples are exact), so for values in [1.024 µs, 17.2 s) it is within
/// half a bucket width of the true sample: a relative error of at most 1 / (2 * kSubBuckets)
/// = 1/64 (1.6 %). Below 1.024 µs the error is at most 16 ns.
struct HistogramLayout {
  static constexpr int kSubBucketBits = 5;
  static constexpr std::uint64_t kSubBuckets = std::uint64_t{1} << kSubBucketBits;  // 32
  static constexpr int kFirstOctave = 10;  // 1024 ns
  static constexpr int kLastOctave = 33;   // [8.6 s, 17.2 s)
  static constexpr std::size_t kBuckets =
      kSubBuckets * (1 + static_cast<std::size_t>(kLastOctave - kFirstOctave + 1));  // 800
  static constexpr double kMaxRelativeError = 1.0 / (2.0 * kSubBuckets);
  static constexpr std::uint64_t kLinearLimit = std::uint64_t{1} << kFirstOctave;
  static constexpr std::uint64_t kRangeLimit = std::uint64_t{1} << (kLastOctave + 1);

  /// Index of the bucket holding ns.
  [[nodiscard]] static constexpr std::size_t bucket_of(std::uint64_t ns) noexcept {
    if (ns < kLinearLimit) {
      return static_cast<std::size_t>(ns >> (kFirstOctave - kSubBucketBits));
    }
    if (ns >= kRangeLimit) {
      return kBuckets - 1;
    }
    const int k = std::bit_width(ns) - 1;  // ns in [2^k, 2^(k+1))
    const auto octave = static_cast<std::uint64_t>(k - kFirstOctave);
    const std::uint64_t sub = (ns >> (k - kSubBucketBits)) - kSubBuckets;
    return static_cast<std::size_t>(kSubBuckets * (1 + octave) + sub);
  }

  /// Smallest value in bucket i.
  [[nodiscard]] static constexpr std::uint64_t lower_bound(std::size_t i) noexcept {
    if (i < kSubBuckets) {
      return static_cast<std::uint64_t>(i) << (kFirstOctave - kSubBucketBits);
    }
    const std::uint64_t octave = i / kSubBuckets - 1;
    const std::uint64_t sub = i % kSubBuckets;
    const int k = kFirstOctave + static_cast<int>(octave);
    return (kSubBuckets + sub) << (k - kSubBucketBits);
  }

  /// One past the largest value in bucket i.
  [[nodiscard]] static constexpr std::uint64_t upper_bound(std::size_t i) noexcept {
    return i + 1 < kBuckets ? lower_bound(i + 1) : kRangeLimit;
  }
};

/// A copy of a LatencyHistogram's counts: quantiles, mean, merge. A plain value (6.4 kB).
class HistogramSnapshot {
 public:
  using Layout = HistogramLayout;

  [[nodiscard]] std::uint64_t count() const noexcept { return count_; }
  [[nodiscard]] std::chrono::nanoseconds min() const noexcept {
    return std::chrono::nanoseconds(count_ == 0 ? 0 : static_cast<std::int64_t>(min_));
  }
  [[nodiscard]] std::chrono::nanoseconds max() const noexcept {
    return std::chrono::nanoseconds(static_cast<std::int64_t>(max_));
  }
  /// Arithmetic mean, 0 when empty. Exact when the writer was idle during the snapshot.
  [[nodiscard]] double mean_ns() const noexcept {
    if (count_ == 0) {
      return 0.0;
    }
    // A concurrent snapshot may see the sum of a record whose bucket it missed; the clamp
    // keeps the mean inside the observed range.
    const double m = static_cast<double>(sum_) / static_cast<double>(count_);
    return std::clamp(m, static_cast<double>(min_), static_cast<double>(max_));
  }

  /// The value at quantile q in [0, 1]: the ceil(q * count())-th smallest sample (the
  /// smallest for q = 0), to within HistogramLayout's error. 0 when empty.
  [[nodiscard]] std::chrono::nanoseconds quantile(double q) const noexcept {
    if (count_ == 0) {
      return std::chrono::nanoseconds(0);
    }
    q = std::clamp(q, 0.0, 1.0);
    const auto rank = std::clamp<std::uint64_t>(
        static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_))), 1, count_);
    // The extremes are tracked exactly.
    if (rank == 1) {
      return min();
    }
    if (rank == count_) {
      return max();
    }
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < Layout::kBuckets; ++i) {
      seen += counts_[i];
      if (seen >= rank) {
        const std::uint64_t lo = Layout::lower_bound(i);
        const std::uint64_t mid = lo + (Layout::upper_bound(i) - lo) / 2;
        return std::chrono::nanoseconds(static_cast<std::int64_t>(std::clamp(mid, min_, max_)));
      }
    }
    return max();
  }
  [[nodiscard]] std::chrono::nanoseconds p50() const noexcept { return quantile(0.50); }
  [[nodiscard]] std::chrono::nanoseconds p90() const noexcept { return quantile(0.90); }
  [[nodiscard]] std::chrono::nanoseconds p99() const noexcept { return quantile(0.99); }

  /// Number of samples in bucket i (see HistogramLayout).
  [[nodiscard]] std::uint64_t bucket(std::size_t i) const noexcept { return counts_[i]; }

  /// Adds other's samples to this one, e.g. to combine stages or runs.
  void merge(const HistogramSnapshot& other) noexcept {
    for (std::size_t i = 0; i < Layout::kBuckets; ++i) {
      counts_[i] += other.counts_[i];
    }
    count_ += other.count_;
    sum_ += other.sum_;
    min_ = std::min(min_, other.min_);
    max_ = std::max(max_, other.max_);
  }

 private:
  friend class LatencyHistogram;

  std::array<std::uint64_t, Layout::kBuckets> counts_{};
  std::uint64_t count_{0};  // always the sum of counts_
  std::uint64_t sum_{0};
  std::uint64_t min_{std::numeric_limits<std::uint64_t>::max()};
  std::uint64_t max_{0};
};

/// Histogram of durations with a fixed bucket array (HistogramLayout), for one writer.
///
/// Threading: exactly one thread calls record(); it is wait-free and allocation-free (plain
/// load + store on relaxed/release atomics, no read-modify-write). Any thread may call
/// snapshot() concurrently. A snapshot's count() is the sum of the bucket counts it read,
/// each bucket never goes back between successive snapshots, and its min/max/sum cover at
/// least those samples (the writer publishes min, max and sum before the bucket with a
/// release store; the reader acquires every bucket before reading them).
class LatencyHistogram {
 public:
  using Layout = HistogramLayout;

  LatencyHistogram() = default;
  LatencyHistogram(const LatencyHistogram&) = delete;
  LatencyHistogram& operator=(const LatencyHistogram&) = delete;

  /// Records one duration; negative durations (an origin stamp from the future) count as 0.
  void record(std::chrono::nanoseconds d) noexcept {
    record_ns(d.count() < 0 ? 0 : static_cast<std::uint64_t>(d.count()));
  }

  void record_ns(std::uint64_t ns) noexcept {
    sum_.store(sum_.load(std::memory_order_relaxed) + ns, std::memory_order_relaxed);
    if (ns < min_.load(std::memory_order_relaxed)) {
      min_.store(ns, std::memory_order_relaxed);
    }
    if (ns > max_.load(std::memory_order_relaxed)) {
      max_.store(ns, std::memory_order_relaxed);
    }
    std::atomic<std::uint64_t>& b = counts_[Layout::bucket_of(ns)];
    b.store(b.load(std::memory_order_relaxed) + 1, std::memory_order_release);
  }

  /// Copies the counts into out without allocating.
  void snapshot_into(HistogramSnapshot& out) const noexcept {
    std::uint64_t total = 0;
    for (std::size_t i = 0; i < Layout::kBuckets; ++i) {
      out.counts_[i] = counts_[i].load(std::memory_order_acquire);
      total += out.counts_[i];
    }
    out.count_ = total;
    out.sum_ = sum_.load(std::memory_order_relaxed);
    out.min_ = min_.load(std::memory_order_relaxed);
    out.max_ = max_.load(std::memory_order_relaxed);
  }

  [[nodiscard]] HistogramSnapshot snapshot() const noexcept {
    HistogramSnapshot s;
    snapshot_into(s);
    return s;
  }

 private:
  std::array<std::atomic<std::uint64_t>, Layout::kBuckets> counts_{};
  std::atomic<std::uint64_t> sum_{0};
  std::atomic<std::uint64_t> min_{std::numeric_limits<std::uint64_t>::max()};
  std::atomic<std::uint64_t> max_{0};
};

}  // namespace topex::rt
