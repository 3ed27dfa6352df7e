#include "rt/latency_histogram.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

namespace rt {

namespace {
constexpr std::int64_t kSub = std::int64_t{1} << LatencyHistogram::kSubBucketBits;
constexpr std::uint64_t kMaxValue = (std::uint64_t{1} << LatencyHistogram::kMaxBit) - 1;
}  // namespace

std::size_t LatencyHistogram::bucket_of(std::int64_t value_ns) noexcept {
  // HDR-style: below 2*kSub one bucket per nanosecond; above, the top kSubBucketBits+1 bits select
  // the bucket, so bucket width doubles each octave while the relative width stays <= 1/kSub.
  const std::uint64_t v =
      std::min<std::uint64_t>(value_ns < 0 ? 0 : static_cast<std::uint64_t>(value_ns), kMaxValue);
  const int msb = 63 - std::countl_zero(v | 1);
  const int shift = std::max(0, msb - kSubBucketBits);
  return (static_cast<std::size_t>(shift) << kSubBucketBits) + static_cast<std::size_t>(v >> shift);
}

std::int64_t LatencyHistogram::bucket_upper(std::size_t bucket) noexcept {
  if (bucket < static_cast<std::size_t>(2 * kSub)) return static_cast<std::int64_t>(bucket);
  const std::size_t shift = (bucket >> kSubBucketBits) - 1;
  const std::uint64_t mantissa = bucket - (shift << kSubBucketBits);
  return static_cast<std::int64_t>(((mantissa + 1) << shift) - 1);
}

void LatencyHistogram::record(std::int64_t value_ns) noexcept {
  const std::int64_t v = std::max<std::int64_t>(value_ns, 0);
  ++buckets_[bucket_of(v)];
  if (count_ == 0) {
    min_ns_ = max_ns_ = v;
  } else {
    min_ns_ = std::min(min_ns_, v);
    max_ns_ = std::max(max_ns_, v);
  }
  ++count_;
  sum_ns_ += static_cast<long double>(v);
}

void LatencyHistogram::clear() noexcept {
  *this = LatencyHistogram{};
}

void LatencyHistogram::merge(const LatencyHistogram& other) noexcept {
  if (other.count_ == 0) return;
  for (std::size_t i = 0; i < kBucketCount; ++i) buckets_[i] += other.buckets_[i];
  min_ns_ = count_ ? std::min(min_ns_, other.min_ns_) : other.min_ns_;
  max_ns_ = count_ ? std::max(max_ns_, other.max_ns_) : other.max_ns_;
  count_ += other.count_;
  sum_ns_ += other.sum_ns_;
}

std::int64_t LatencyHistogram::percentile(double q) const noexcept {
  if (count_ == 0) return 0;
  const double clamped = std::clamp(std::isnan(q) ? 1.0 : q, 0.0, 1.0);
  // Rank of the order statistic (1-based): the smallest r with r >= q * count.
  const auto rank = std::max<std::uint64_t>(
      1, static_cast<std::uint64_t>(std::ceil(clamped * static_cast<double>(count_))));
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < kBucketCount; ++i) {
    seen += buckets_[i];
    if (seen >= rank) return std::clamp(bucket_upper(i), min_ns_, max_ns_);
  }
  return max_ns_;
}

LatencySummary LatencyHistogram::summary() const noexcept {
  LatencySummary s;
  s.count = count_;
  if (count_ == 0) return s;
  s.min_ns = min_ns_;
  s.max_ns = max_ns_;
  s.p50_ns = percentile(0.50);
  s.p99_ns = percentile(0.99);
  s.mean_ns = static_cast<double>(sum_ns_ / static_cast<long double>(count_));
  return s;
}

}  // namespace rt
