#pragma once
/// A fixed-size latency histogram: log-linear buckets (64 per octave, under 1.6 % relative error),
/// exact below 128 ns, up to about 18 minutes. Recording is a few instructions; nothing allocates.

#include <array>
#include <cstdint>

namespace rt {

/// Order statistics of a LatencyHistogram, in nanoseconds.
struct LatencySummary {
  std::uint64_t count = 0;  ///< values recorded
  std::int64_t min_ns = 0;  ///< smallest value (exact); 0 when count == 0
  std::int64_t p50_ns = 0;  ///< median (bucket upper bound, clamped to max)
  std::int64_t p99_ns = 0;  ///< 99th percentile (bucket upper bound, clamped to max)
  std::int64_t max_ns = 0;  ///< largest value (exact)
  double mean_ns = 0.0;     ///< arithmetic mean (exact)
};

/// Histogram of durations in nanoseconds, for one writer. Negative values count as 0. RT-safe.
class LatencyHistogram {
 public:
  static constexpr int kSubBucketBits = 6;  ///< 64 sub-buckets per power of two
  static constexpr int kMaxBit = 40;        ///< values up to 2^40 ns (~18 min); larger saturate
  static constexpr std::size_t kBucketCount = static_cast<std::size_t>(kMaxBit - kSubBucketBits + 1)
                                              << kSubBucketBits;

  /// Adds one value. RT-safe.
  void record(std::int64_t value_ns) noexcept;

  /// Forgets every value. RT-safe.
  void clear() noexcept;

  /// Adds every value of other (as if recorded here).
  void merge(const LatencyHistogram& other) noexcept;

  /// Smallest v such that at least fraction q (0..1) of the values are <= v (to bucket precision,
  /// never above max). 0 when empty. Scans the buckets: a few microseconds. RT-safe.
  std::int64_t percentile(double q) const noexcept;

  /// count, min, p50, p99, max, mean. RT-safe.
  LatencySummary summary() const noexcept;

  std::uint64_t count() const noexcept { return count_; }             ///< values recorded
  std::int64_t max() const noexcept { return max_ns_; }               ///< largest value, ns
  std::int64_t min() const noexcept { return count_ ? min_ns_ : 0; }  ///< smallest value, ns

  /// The bucket a value falls in, and the largest value in a bucket (for tests and tools).
  static std::size_t bucket_of(std::int64_t value_ns) noexcept;
  static std::int64_t bucket_upper(std::size_t bucket) noexcept;

 private:
  std::array<std::uint64_t, kBucketCount> buckets_{};
  std::uint64_t count_ = 0;
  std::int64_t min_ns_ = 0;
  std::int64_t max_ns_ = 0;
  long double sum_ns_ = 0.0L;
};

}  // namespace rt
