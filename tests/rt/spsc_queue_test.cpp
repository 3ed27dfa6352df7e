#include "rt/spsc_queue.hpp"

#include <memory>

#include <gtest/gtest.h>

namespace {

TEST(SpscQueue, PopsInPushOrderAndReportsEmpty) {
  rt::SpscQueue<int, 8> q;
  int out = -1;
  EXPECT_FALSE(q.try_pop(out));
  EXPECT_EQ(out, -1);
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(q.try_push(i));
  EXPECT_EQ(q.size_approx(), 5u);
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(q.try_pop(out));
    EXPECT_EQ(out, i);
  }
  EXPECT_FALSE(q.try_pop(out));
  EXPECT_TRUE(q.empty_approx());
}

TEST(SpscQueue, RefusesPushWhenFullAndKeepsContents) {
  rt::SpscQueue<int, 4> q;
  static_assert(rt::SpscQueue<int, 4>::capacity() == 4);
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(q.try_push(i));
  EXPECT_FALSE(q.try_push(99));
  int out = 0;
  ASSERT_TRUE(q.try_pop(out));
  EXPECT_EQ(out, 0);
  EXPECT_TRUE(q.try_push(4));
  for (int want = 1; want <= 4; ++want) {
    ASSERT_TRUE(q.try_pop(out));
    EXPECT_EQ(out, want);
  }
}

TEST(SpscQueue, WrapsAroundManyTimes) {
  rt::SpscQueue<std::uint32_t, 4> q;
  std::uint32_t next_in = 0, next_out = 0, out = 0;
  for (int round = 0; round < 1000; ++round) {
    const int n = 1 + round % 4;
    for (int i = 0; i < n; ++i) ASSERT_TRUE(q.try_push(next_in++));
    for (int i = 0; i < n; ++i) {
      ASSERT_TRUE(q.try_pop(out));
      ASSERT_EQ(out, next_out++);
    }
  }
}

TEST(SpscQueue, HoldsMoveOnlyTypesAndDestroysLeftovers) {
  auto tracker = std::make_shared<int>(0);
  {
    rt::SpscQueue<std::unique_ptr<std::shared_ptr<int>>, 4> q;
    ASSERT_TRUE(q.try_push(std::make_unique<std::shared_ptr<int>>(tracker)));
    ASSERT_TRUE(q.try_emplace(std::make_unique<std::shared_ptr<int>>(tracker)));
    EXPECT_EQ(tracker.use_count(), 3);
    std::unique_ptr<std::shared_ptr<int>> out;
    ASSERT_TRUE(q.try_pop(out));
    ASSERT_TRUE(out);
    out.reset();
    EXPECT_EQ(tracker.use_count(), 2);
  }
  EXPECT_EQ(tracker.use_count(), 1);  // the element left in the queue was destroyed with it
}

TEST(SpscQueue, FailedMovePushLeavesValueIntact) {
  rt::SpscQueue<std::unique_ptr<int>, 2> q;
  ASSERT_TRUE(q.try_push(std::make_unique<int>(1)));
  ASSERT_TRUE(q.try_push(std::make_unique<int>(2)));
  auto third = std::make_unique<int>(3);
  EXPECT_FALSE(q.try_push(std::move(third)));
  ASSERT_TRUE(third);
  EXPECT_EQ(*third, 3);
}

TEST(SpscQueue, IndicesLiveOnSeparateCacheLines) {
  using Q = rt::SpscQueue<char, 2>;
  EXPECT_GE(alignof(Q), rt::kCacheLine);
  EXPECT_GE(sizeof(Q), 3 * rt::kCacheLine);
}

}  // namespace
