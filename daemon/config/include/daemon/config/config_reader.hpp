#pragma once
/// Typed, checked reading of one YAML mapping. Every getter names the key it reads; every
/// failure throws ConfigError with file, line and dotted key path; finish() rejects keys that
/// no getter asked for, so a typo is never silently ignored.

#include <array>
#include <cstddef>
#include <initializer_list>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "daemon/config/yaml_node.hpp"

namespace valved {

/// A closed/open interval a number must lie in.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;

  static Range any() { return {}; }
  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Range non_negative() { return {0.0, std::numeric_limits<double>::infinity(), false, false}; }
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Range open_closed(double lo, double hi) { return {lo, hi, true, false}; }

  bool contains(double v) const noexcept;
  std::string describe() const;  ///< e.g. "> 0", "in [0, 1]"
};

class ConfigReader {
 public:
  /// `node` must be a mapping (else ConfigError); `path` is the dotted prefix ("" at the root).
  ConfigReader(const YamlNode& node, std::string file, std::string path);

  bool has(std::string_view key) const;

  double number(std::string_view key, Range range = Range::any());
  double number(std::string_view key, double fallback, Range range);
  long integer(std::string_view key, long fallback, long lo, long hi);
  long integer(std::string_view key, long lo, long hi);
  bool boolean(std::string_view key, bool fallback);
  std::string string(std::string_view key);
  std::string string(std::string_view key, std::string fallback);
  /// One of `options`; the error lists them.
  std::string choice(std::string_view key, std::string fallback, std::initializer_list<const char*> options);
  /// A sequence of exactly N numbers.
  template <std::size_t N>
  std::array<double, N> numbers(std::string_view key, Range range = Range::any()) {
    std::array<double, N> out{};
    const auto v = number_list(key, N, range);
    for (std::size_t i = 0; i < N; ++i) out[i] = v[i];
    return out;
  }
  template <std::size_t N>
  std::array<double, N> numbers(std::string_view key, std::array<double, N> fallback, Range range) {
    if (!has(key)) {
      note_asked(key);
      return fallback;
    }
    return numbers<N>(key, range);
  }
  /// A sequence of numbers; `count` 0 means any length.
  std::vector<double> number_list(std::string_view key, std::size_t count, Range range = Range::any());
  std::vector<std::string> string_list(std::string_view key);

  /// A nested mapping (required).
  ConfigReader child(std::string_view key);
  std::optional<ConfigReader> optional_child(std::string_view key);
  /// A sequence whose items are mappings.
  std::vector<ConfigReader> child_list(std::string_view key);
  /// The raw node (marks the key as read); nullptr when absent.
  const YamlNode* raw(std::string_view key);

  /// Throws for the first key of this mapping no getter asked for.
  void finish() const;

  /// Throws a ConfigError located at `key` (or at the mapping itself when the key is absent).
  [[noreturn]] void fail(std::string_view key, const std::string& what) const;
  /// Location of `key` (line) or of the mapping.
  int line_of(std::string_view key) const;
  std::string key_path(std::string_view key) const;
  const std::string& file() const noexcept { return file_; }
  const std::string& path() const noexcept { return path_; }
  int line() const noexcept { return node_->line; }

  /// Number from a scalar node, with the checks of number(); used for list items too.
  static double to_number(const YamlNode& n, const std::string& file, const std::string& key, Range range);

 private:
  const YamlNode* find(std::string_view key) const;
  const YamlNode& require(std::string_view key);
  void note_asked(std::string_view key);

  const YamlNode* node_;
  std::string file_;
  std::string path_;
  std::vector<bool> used_;
  std::vector<std::string> asked_;
};

}  // namespace valved
