// Two threads hammer SpscQueue and LatestValue; built twice (plain and -fsanitize=thread), so a
// data race or a missing acquire/release fails here under TSan even when the values look right.
#include <array>
#include <atomic>
#include <cstdint>
#include <thread>

#include <gtest/gtest.h>

#include "rt/latest_value.hpp"
#include "rt/spsc_queue.hpp"

namespace {

#if defined(__SANITIZE_THREAD__)
constexpr std::uint64_t kItems = 300'000;  // TSan runs ~10x slower; this still wraps the ring often
#else
constexpr std::uint64_t kItems = 3'000'000;
#endif

// A payload bigger than a word, so a torn copy would show as mismatched fields.
struct Sample {
  std::uint64_t index = 0;
  std::uint64_t check = 0;
  std::array<std::uint32_t, 6> pad{};
};

Sample make(std::uint64_t i) {
  Sample s;
  s.index = i;
  s.check = i * 0x9E3779B97F4A7C15ull;
  s.pad.fill(static_cast<std::uint32_t>(i));
  return s;
}

bool intact(const Sample& s) {
  if (s.check != s.index * 0x9E3779B97F4A7C15ull) return false;
  for (auto p : s.pad) {
    if (p != static_cast<std::uint32_t>(s.index)) return false;
  }
  return true;
}

TEST(SpscQueueStress, EveryItemArrivesOnceInOrderIntact) {
  auto q = std::make_unique<rt::SpscQueue<Sample, 256>>();
  std::atomic<bool> producer_done{false};
  std::uint64_t full_retries = 0;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kItems; ++i) {
      const Sample s = make(i);
      while (!q->try_push(s)) {
        ++full_retries;
        std::this_thread::yield();
      }
    }
    producer_done.store(true, std::memory_order_release);
  });
  std::uint64_t expected = 0, broken = 0, out_of_order = 0;
  Sample s;
  while (expected < kItems) {
    if (q->try_pop(s)) {
      if (!intact(s)) ++broken;
      if (s.index != expected) ++out_of_order;
      expected = s.index + 1;
    } else {
      std::this_thread::yield();
    }
  }
  producer.join();
  EXPECT_EQ(broken, 0u);
  EXPECT_EQ(out_of_order, 0u);
  EXPECT_EQ(expected, kItems);
  EXPECT_FALSE(q->try_pop(s));  // nothing extra appeared
  RecordProperty("full_retries", static_cast<int>(std::min<std::uint64_t>(full_retries, 1u << 30)));
}

TEST(LatestValueStress, ReaderSeesOnlyCompleteValuesWithRisingSequence) {
  rt::LatestValue<Sample> box;
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (std::uint64_t i = 1; i <= kItems; ++i) box.write(make(i));
    done.store(true, std::memory_order_release);
  });
  std::uint64_t last_seq = 0, reads = 0, fresh = 0, torn = 0, backwards = 0, mismatched = 0;
  Sample s;
  for (;;) {
    const bool finished = done.load(std::memory_order_acquire);
    const std::uint64_t seq = box.read(s);
    ++reads;
    if (seq != 0) {
      if (!intact(s)) ++torn;
      if (seq < last_seq) ++backwards;
      if (s.index != seq) ++mismatched;  // the writer's i is its write number: they must agree
      if (seq > last_seq) ++fresh;
      last_seq = seq;
    }
    if (finished) break;  // the read after the writer finished must see its last value
  }
  writer.join();
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(backwards, 0u);
  EXPECT_EQ(mismatched, 0u);
  EXPECT_EQ(last_seq, kItems);
  EXPECT_EQ(s.index, kItems);
  EXPECT_GT(fresh, 1u);
}

TEST(LatestValueStress, WriterNeverWaitsForASlowReader) {
  // The reader holds its slot (peek) while the writer keeps going: the writer must finish anyway.
  rt::LatestValue<Sample> box;
  box.write(make(1));
  std::uint64_t seq = 0;
  const Sample& held = box.peek(&seq);
  std::thread writer([&] {
    for (std::uint64_t i = 2; i <= 100'000; ++i) box.write(make(i));
  });
  writer.join();  // would hang if the writer waited for the reader
  EXPECT_EQ(seq, 1u);
  EXPECT_TRUE(intact(held));
  EXPECT_EQ(held.index, 1u);  // the held slot was never overwritten
  Sample newest;
  EXPECT_EQ(box.read(newest), 100'000u);
  EXPECT_EQ(newest.index, 100'000u);
}

}  // namespace
