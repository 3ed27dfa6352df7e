#pragma once
/// A wait-free "latest value" box: one writer publishes, one reader takes the newest complete
/// value. How the newest vision estimate enters the control cycle and how loop statistics leave it.

#include <atomic>
#include <cstdint>
#include <type_traits>

#include "rt/cache_line.hpp"

namespace rt {

/// Triple buffer for exactly one writer thread and one reader thread. The writer never blocks and
/// never waits for the reader; the reader never sees a torn value. Each write gets a sequence number
/// (1, 2, ...) so the reader can tell a fresh value from a repeated one and detect stale data.
/// Every operation is one atomic exchange at most: wait-free and allocation-free. RT-safe.
template <class T>
class LatestValue {
  static_assert(std::is_default_constructible_v<T>, "LatestValue<T>: T must be default-constructible");
  static_assert(std::is_nothrow_copy_assignable_v<T>, "LatestValue<T>: T must be nothrow copy-assignable");

 public:
  LatestValue() noexcept = default;
  LatestValue(const LatestValue&) = delete;
  LatestValue& operator=(const LatestValue&) = delete;

  /// Writer only: publishes value (copied into the writer's private slot, then swapped in). RT-safe.
  void write(const T& value) noexcept {
    Slot& s = slots_[back_];
    s.value = value;
    s.sequence = ++written_;
    // acq_rel: release publishes the slot; acquire makes the slot handed back (last read by the
    // reader) safe to overwrite next time.
    const std::uint8_t previous =
        middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh), std::memory_order_acq_rel);
    back_ = static_cast<std::uint8_t>(previous & kIndexMask);
  }

  /// Reader only: copies the newest complete value into out and returns its sequence number;
  /// returns 0 and leaves out untouched when nothing was written yet. RT-safe.
  std::uint64_t read(T& out) noexcept {
    const Slot* s = take();
    if (s->sequence != 0) out = s->value;
    return s->sequence;
  }

  /// Reader only: sequence number of the newest value (0: none yet), without copying it. RT-safe.
  std::uint64_t sequence() noexcept { return take()->sequence; }

  /// Reader only: the newest value in place (valid until this reader's next call), and its
  /// sequence number in *sequence (0: none yet, the value is then T{}). RT-safe.
  const T& peek(std::uint64_t* sequence = nullptr) noexcept {
    const Slot* s = take();
    if (sequence != nullptr) *sequence = s->sequence;
    return s->value;
  }

 private:
  struct alignas(kCacheLine) Slot {
    T value{};
    std::uint64_t sequence = 0;
  };

  static constexpr std::uint8_t kIndexMask = 0x3;
  static constexpr std::uint8_t kFresh = 0x4;

  const Slot* take() noexcept {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) != 0) {
      const std::uint8_t previous = middle_.exchange(front_, std::memory_order_acq_rel);
      front_ = static_cast<std::uint8_t>(previous & kIndexMask);
    }
    return &slots_[front_];
  }

  Slot slots_[3];
  // Slot ownership: back_ is the writer's, front_ the reader's, middle_ the one in flight (with the
  // fresh bit set while it holds a value the reader has not taken). Exchanges keep them distinct.
  alignas(kCacheLine) std::atomic<std::uint8_t> middle_{1};
  alignas(kCacheLine) std::uint8_t back_ = 0;
  std::uint64_t written_ = 0;
  alignas(kCacheLine) std::uint8_t front_ = 2;
};

}  // namespace rt
