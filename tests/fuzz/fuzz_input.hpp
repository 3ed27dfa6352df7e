#pragma once
/// Reads typed values off a fuzzer's input, front to back; past the end every read is zero, so a
/// target never needs to check the length first. Shared by the fuzz targets in tests/fuzz/.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace fuzz {

class FuzzInput {
 public:
  FuzzInput(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  std::size_t left() const { return size_ - pos_; }
  const std::uint8_t* here() const { return data_ + pos_; }

  /// Raw bytes into dst; zeros past the end.
  void bytes(void* dst, std::size_t n) {
    const std::size_t k = n < left() ? n : left();
    if (k > 0) std::memcpy(dst, here(), k);
    if (k < n) std::memset(static_cast<char*>(dst) + k, 0, n - k);
    pos_ += k;
  }
  template <class T>
  T take() {
    T v{};
    bytes(&v, sizeof v);
    return v;
  }
  std::uint8_t byte() { return take<std::uint8_t>(); }
  /// In [0, n); 0 when n is 0.
  std::uint32_t below(std::uint32_t n) { return n == 0 ? 0 : take<std::uint32_t>() % n; }
  /// A string of up to max_len bytes, its length from one byte (any bytes, NUL included).
  std::string text(std::size_t max_len) {
    std::size_t n = byte();
    if (n > max_len) n = max_len;
    if (n > left()) n = left();
    std::string s(reinterpret_cast<const char*>(here()), n);
    pos_ += n;
    return s;
  }
  /// Everything not read yet.
  std::string rest() {
    std::string s(reinterpret_cast<const char*>(here()), left());
    pos_ = size_;
    return s;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

}  // namespace fuzz

/// A property the target checks: on failure it says which and aborts, so libFuzzer keeps the
/// input and the replay test fails.
#define FUZZ_CHECK(cond)                                                                 \
  do {                                                                                   \
    if (!(cond)) {                                                                       \
      std::fprintf(stderr, "%s:%d: fuzz check failed: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                      \
    }                                                                                    \
  } while (false)
