#include "rt/latency_histogram.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace {

TEST(LatencyHistogram, EveryValueFallsInABucketWhoseUpperBoundIsWithinOnePointSixPercent) {
  constexpr std::uint32_t kSeed = 20150824;
  std::mt19937_64 rng(kSeed);
  std::uniform_int_distribution<int> bits(0, 39);
  for (int i = 0; i < 200000; ++i) {
    const std::int64_t v = static_cast<std::int64_t>(rng() >> (63 - bits(rng)));
    const std::size_t b = rt::LatencyHistogram::bucket_of(v);
    ASSERT_LT(b, rt::LatencyHistogram::kBucketCount) << "seed " << kSeed << " v " << v;
    const std::int64_t upper = rt::LatencyHistogram::bucket_upper(b);
    ASSERT_GE(upper, v) << "seed " << kSeed;
    ASSERT_LE(static_cast<double>(upper - v), std::max(0.0, static_cast<double>(v) / 64.0))
        << "seed " << kSeed;
    if (b > 0) {
      ASSERT_LT(rt::LatencyHistogram::bucket_upper(b - 1), v) << "seed " << kSeed;
    }
  }
}

TEST(LatencyHistogram, SmallValuesAreExact) {
  for (std::int64_t v = 0; v < 128; ++v) {
    EXPECT_EQ(rt::LatencyHistogram::bucket_upper(rt::LatencyHistogram::bucket_of(v)), v);
  }
}

TEST(LatencyHistogram, PercentilesMatchSortedSampleToBucketPrecision) {
  constexpr std::uint32_t kSeed = 7;
  std::mt19937_64 rng(kSeed);
  std::lognormal_distribution<double> dist(std::log(50'000.0), 0.6);  // ~50 us wake-ups
  rt::LatencyHistogram h;
  std::vector<std::int64_t> sample;
  for (int i = 0; i < 50000; ++i) {
    const auto v = static_cast<std::int64_t>(dist(rng));
    h.record(v);
    sample.push_back(v);
  }
  std::sort(sample.begin(), sample.end());
  for (double q : {0.5, 0.9, 0.99, 0.999}) {
    const auto rank = static_cast<std::size_t>(std::ceil(q * sample.size()));
    const std::int64_t exact = sample[rank - 1];
    const std::int64_t got = h.percentile(q);
    EXPECT_GE(got, exact) << "q " << q << " seed " << kSeed;
    EXPECT_LE(got - exact, exact / 64 + 1) << "q " << q << " seed " << kSeed;
  }
  const rt::LatencySummary s = h.summary();
  EXPECT_EQ(s.count, sample.size());
  EXPECT_EQ(s.min_ns, sample.front());
  EXPECT_EQ(s.max_ns, sample.back());
  EXPECT_EQ(h.percentile(1.0), sample.back());
}

TEST(LatencyHistogram, EmptyHistogramSummarisesToZeros) {
  rt::LatencyHistogram h;
  const rt::LatencySummary s = h.summary();
  EXPECT_EQ(s.count, 0u);
  EXPECT_EQ(s.p99_ns, 0);
  EXPECT_EQ(s.max_ns, 0);
}

TEST(LatencyHistogram, NegativeAndHugeValuesSaturate) {
  rt::LatencyHistogram h;
  h.record(-5);
  h.record(std::int64_t{1} << 50);
  EXPECT_EQ(h.count(), 2u);
  EXPECT_EQ(h.min(), 0);
  EXPECT_EQ(h.max(), std::int64_t{1} << 50);  // the exact max survives the saturated bucket
  EXPECT_EQ(rt::LatencyHistogram::bucket_of(std::int64_t{1} << 50), rt::LatencyHistogram::kBucketCount - 1);
}

TEST(LatencyHistogram, MergeEqualsRecordingEverythingInOne) {
  rt::LatencyHistogram a, b, all;
  for (int i = 0; i < 1000; ++i) {
    (i % 2 ? a : b).record(i * 137);
    all.record(i * 137);
  }
  a.merge(b);
  EXPECT_EQ(a.count(), all.count());
  EXPECT_EQ(a.summary().p99_ns, all.summary().p99_ns);
  EXPECT_EQ(a.summary().p50_ns, all.summary().p50_ns);
  EXPECT_EQ(a.min(), all.min());
  EXPECT_EQ(a.max(), all.max());
}

}  // namespace
