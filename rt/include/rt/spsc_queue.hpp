#pragma once
/// A wait-free single-producer/single-consumer ring queue: how data leaves the control cycle
/// (status snapshots, fault records) and how vision results reach it, without locks or allocation.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <new>
#include <type_traits>
#include <utility>

#include "rt/cache_line.hpp"

namespace rt {

/// Bounded FIFO of N elements (N a power of two) for exactly one producer thread and one consumer
/// thread. Storage is inside the object: nothing allocates after construction. Every operation is
/// wait-free (a bounded number of steps, no retry loop). RT-safe.
template <class T, std::size_t N>
class SpscQueue {
  static_assert(N >= 2 && (N & (N - 1)) == 0, "SpscQueue capacity must be a power of two >= 2");
  static_assert(std::is_trivially_copyable_v<T> || std::is_nothrow_move_constructible_v<T>,
                "SpscQueue<T>: T must be trivially copyable or nothrow move-constructible");
  static_assert(std::is_nothrow_destructible_v<T>, "SpscQueue<T>: T must be nothrow destructible");

 public:
  using value_type = T;

  SpscQueue() noexcept = default;
  SpscQueue(const SpscQueue&) = delete;
  SpscQueue& operator=(const SpscQueue&) = delete;
  /// Destroys what is still queued; neither side may be running.
  ~SpscQueue() {
    if constexpr (!std::is_trivially_destructible_v<T>) {
      while (destroy_oldest()) {
      }
    }
  }

  /// Number of elements the queue holds when full.
  static constexpr std::size_t capacity() noexcept { return N; }

  /// Producer only: constructs an element in place; false (and nothing constructed) when full.
  template <class... Args>
  [[nodiscard]] bool try_emplace(Args&&... args) noexcept(std::is_nothrow_constructible_v<T, Args...>) {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_cache_ >= N) {
      // Refresh the consumer's index only when the cached one says full: one shared read per wrap.
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head - tail_cache_ >= N) return false;
    }
    ::new (static_cast<void*>(slot(head))) T(std::forward<Args>(args)...);
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  /// Producer only: copies value in; false when full. RT-safe.
  [[nodiscard]] bool try_push(const T& value) noexcept(std::is_nothrow_copy_constructible_v<T>) {
    return try_emplace(value);
  }

  /// Producer only: moves value in; false (value untouched) when full. RT-safe.
  [[nodiscard]] bool try_push(T&& value) noexcept { return try_emplace(std::move(value)); }

  /// Consumer only: moves the oldest element into out; false (out untouched) when empty. RT-safe.
  [[nodiscard]] bool try_pop(T& out) noexcept {
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_cache_) {
      head_cache_ = head_.load(std::memory_order_acquire);
      if (tail == head_cache_) return false;
    }
    T* p = slot(tail);
    out = std::move(*p);
    p->~T();
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  /// Elements queued at some instant during the call; exact only when both sides are idle.
  std::size_t size_approx() const noexcept {
    const std::uint64_t tail = tail_.load(std::memory_order_acquire);
    const std::uint64_t head = head_.load(std::memory_order_acquire);
    return head >= tail ? static_cast<std::size_t>(head - tail) : 0;
  }

  /// True when size_approx() is zero.
  bool empty_approx() const noexcept { return size_approx() == 0; }

 private:
  T* slot(std::uint64_t index) noexcept {
    return std::launder(reinterpret_cast<T*>(storage_ + (index & (N - 1)) * sizeof(T)));
  }

  bool destroy_oldest() noexcept {
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    slot(tail)->~T();
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  // 64-bit indices never wrap in practice (centuries at a push per nanosecond), so full is
  // head - tail == N without a wasted slot. Each side's index and its cache of the other side's
  // live on their own cache line: the producer writes only its line, the consumer only its.
  alignas(kCacheLine) std::atomic<std::uint64_t> head_{0};
  std::uint64_t tail_cache_ = 0;
  alignas(kCacheLine) std::atomic<std::uint64_t> tail_{0};
  std::uint64_t head_cache_ = 0;
  alignas(kCacheLine) alignas(T) std::byte storage_[N * sizeof(T)];
};

}  // namespace rt
