#include "rt/latest_value.hpp"

#include <array>

#include <gtest/gtest.h>

namespace {

struct Pose {
  double x = 0, y = 0, z = 0;
};

TEST(LatestValue, ReportsNothingBeforeTheFirstWrite) {
  rt::LatestValue<Pose> box;
  Pose out{7, 7, 7};
  EXPECT_EQ(box.read(out), 0u);
  EXPECT_EQ(out.x, 7);
  EXPECT_EQ(box.sequence(), 0u);
}

TEST(LatestValue, ReaderGetsTheNewestOfSeveralWrites) {
  rt::LatestValue<Pose> box;
  box.write({1, 0, 0});
  box.write({2, 0, 0});
  box.write({3, 0, 0});
  Pose out;
  EXPECT_EQ(box.read(out), 3u);
  EXPECT_EQ(out.x, 3);
}

TEST(LatestValue, RepeatedReadsWithoutWritesKeepTheSequence) {
  rt::LatestValue<int> box;
  box.write(10);
  int out = 0;
  EXPECT_EQ(box.read(out), 1u);
  EXPECT_EQ(box.read(out), 1u);  // same value again: the reader can tell it is not fresh
  EXPECT_EQ(out, 10);
  box.write(11);
  std::uint64_t seq = 0;
  EXPECT_EQ(box.peek(&seq), 11);
  EXPECT_EQ(seq, 2u);
}

TEST(LatestValue, AlternatingWritesAndReadsNeverLoseTheNewest) {
  rt::LatestValue<std::array<int, 16>> box;
  std::array<int, 16> out{};
  for (int i = 1; i <= 1000; ++i) {
    std::array<int, 16> v;
    v.fill(i);
    box.write(v);
    if (i % 3 == 0) box.write(v);  // a second write of the same value between reads
    ASSERT_GT(box.read(out), 0u);
    for (int e : out) ASSERT_EQ(e, i);
  }
}

}  // namespace
