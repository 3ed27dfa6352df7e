#pragma once
/// Counts heap allocations made by the calling thread, so a test can prove that a real-time
/// path does not allocate. Link `valved_test_alloc` (it replaces the global operator new).

#include <cstdint>

namespace testing_support {

/// Allocations (operator new / new[]) made by this thread since it started.
std::uint64_t thread_allocations() noexcept;

/// operator new allocations of every thread not yet deleted (a leak shows as growth; C++ only:
/// malloc, as OpenCV's buffers use it, is not seen).
std::int64_t live_allocations() noexcept;

/// Counts allocations of this thread within a scope.
class AllocationScope {
 public:
  AllocationScope() noexcept : start_(thread_allocations()) {}
  std::uint64_t count() const noexcept { return thread_allocations() - start_; }

 private:
  std::uint64_t start_;
};

}  // namespace testing_support
