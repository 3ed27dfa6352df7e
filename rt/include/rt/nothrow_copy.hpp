#pragma once
/// rt::NothrowCopy<T>: T with a noexcept copy assignment, for rt::LatestValue. Eigen's fixed-size
/// types never throw on assignment (they never allocate) but do not declare it.

namespace rt {

template <class T>
struct NothrowCopy {
  T value{};
  NothrowCopy() = default;
  NothrowCopy(const T& v) : value(v) {}  // NOLINT: implicit by design
  NothrowCopy(const NothrowCopy&) = default;
  NothrowCopy& operator=(const NothrowCopy& o) noexcept {
    value = o.value;
    return *this;
  }
};

}  // namespace rt
