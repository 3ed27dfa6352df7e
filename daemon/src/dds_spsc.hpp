#pragma once
// Wait-free hand-offs between the control thread and the DDS thread, private to the DDS layer
// (rt/ owns the project's general-purpose ones; these stay here so the DDS layer builds alone).

#include <atomic>
#include <cstddef>
#include <memory>

namespace valved::detail {

// Single-producer/single-consumer ring of fixed capacity, allocated once.
template <class T>
class SpscRing {
 public:
  explicit SpscRing(std::size_t capacity)
      : size_(capacity + 1), slots_(std::make_unique<T[]>(capacity + 1)) {}
  bool push(const T& v) noexcept {
    const std::size_t h = head_.load(std::memory_order_relaxed);
    const std::size_t next = h + 1 == size_ ? 0 : h + 1;
    if (next == tail_.load(std::memory_order_acquire)) return false;
    slots_[h] = v;
    head_.store(next, std::memory_order_release);
    return true;
  }
  bool pop(T& out) noexcept {
    const std::size_t t = tail_.load(std::memory_order_relaxed);
    if (t == head_.load(std::memory_order_acquire)) return false;
    out = slots_[t];
    tail_.store(t + 1 == size_ ? 0 : t + 1, std::memory_order_release);
    return true;
  }

 private:
  const std::size_t size_;
  std::unique_ptr<T[]> slots_;
  alignas(64) std::atomic<std::size_t> head_{0};
  alignas(64) std::atomic<std::size_t> tail_{0};
};

// Latest-value box (triple buffer): the writer never waits, the reader gets the newest value.
template <class T>
class LatestBox {
 public:
  void store(const T& v) noexcept {
    slots_[back_] = v;
    const int prev = middle_.exchange(back_ | kFresh, std::memory_order_acq_rel);
    back_ = prev & kIndex;
  }
  // True and the newest value when one arrived since the last load.
  bool load(T& out) noexcept {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) == 0) return false;
    const int prev = middle_.exchange(front_, std::memory_order_acq_rel);
    front_ = prev & kIndex;
    out = slots_[front_];
    return true;
  }

 private:
  static constexpr int kFresh = 4;
  static constexpr int kIndex = 3;
  T slots_[3]{};
  int back_ = 0;   // writer's
  int front_ = 1;  // reader's
  alignas(64) std::atomic<int> middle_{2};
};

}  // namespace valved::detail
