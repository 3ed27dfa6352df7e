#include "daemon/config/config_reader.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "daemon/config/config_error.hpp"

namespace valved {

namespace {

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(12);
  s << v;
  return s.str();
}

std::string quote(const YamlNode& n) {
  if (n.kind != YamlNode::Kind::kScalar) return n.kind_name();
  if (n.scalar.empty()) return "nothing";
  return "'" + n.scalar + "'";
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

}  // namespace

bool Range::contains(double v) const noexcept {
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

std::string Range::describe() const {
  const bool has_lo = std::isfinite(lo);
  const bool has_hi = std::isfinite(hi);
  if (has_lo && has_hi) {
    return std::string("in ") + (lo_open ? "(" : "[") + fmt(lo) + ", " + fmt(hi) + (hi_open ? ")" : "]");
  }
  if (has_lo) return std::string(lo_open ? "> " : ">= ") + fmt(lo);
  if (has_hi) return std::string(hi_open ? "< " : "<= ") + fmt(hi);
  return "a finite number";
}

ConfigReader::ConfigReader(const YamlNode& node, std::string file, std::string path)
    : node_(&node), file_(std::move(file)), path_(std::move(path)) {
  if (node.kind != YamlNode::Kind::kMapping) {
    throw ConfigError(file_, node.line, path_, std::string("expected a mapping, got ") + quote(node));
  }
  used_.assign(node.map.size(), false);
}

std::string ConfigReader::key_path(std::string_view key) const {
  if (path_.empty()) return std::string(key);
  return path_ + "." + std::string(key);
}

const YamlNode* ConfigReader::find(std::string_view key) const {
  for (const auto& [k, v] : node_->map) {
    if (k == key) return &v;
  }
  return nullptr;
}

bool ConfigReader::has(std::string_view key) const {
  return find(key) != nullptr;
}

void ConfigReader::note_asked(std::string_view key) {
  asked_.emplace_back(key);
  for (std::size_t i = 0; i < node_->map.size(); ++i) {
    if (node_->map[i].first == key) used_[i] = true;
  }
}

const YamlNode& ConfigReader::require(std::string_view key) {
  note_asked(key);
  const YamlNode* n = find(key);
  if (n == nullptr) fail(key, "missing required key");
  return *n;
}

int ConfigReader::line_of(std::string_view key) const {
  const YamlNode* n = find(key);
  if (n == nullptr) return node_->key_line != 0 ? node_->key_line : node_->line;
  return n->key_line != 0 ? n->key_line : n->line;
}

void ConfigReader::fail(std::string_view key, const std::string& what) const {
  throw ConfigError(file_, line_of(key), key_path(key), what);
}

double ConfigReader::to_number(const YamlNode& n, const std::string& file, const std::string& key,
                               Range range) {
  if (n.kind != YamlNode::Kind::kScalar || n.quoted || n.scalar.empty()) {
    throw ConfigError(file, n.line, key,
                      "expected a number, got " + quote(n) + (n.quoted ? " (quoted)" : ""));
  }
  const std::string& s = n.scalar;
  std::string lower = s;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  if (lower.find("nan") != std::string::npos || lower.find("inf") != std::string::npos) {
    throw ConfigError(file, n.line, key, "expected a finite number, got '" + s + "'");
  }
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0') {
    throw ConfigError(file, n.line, key, "expected a number, got '" + s + "'");
  }
  if (errno == ERANGE || !std::isfinite(v)) {
    throw ConfigError(file, n.line, key, "expected a finite number, got '" + s + "'");
  }
  if (!range.contains(v)) {
    throw ConfigError(file, n.line, key, "must be " + range.describe() + ", got " + s);
  }
  return v;
}

double ConfigReader::number(std::string_view key, Range range) {
  return to_number(require(key), file_, key_path(key), range);
}

double ConfigReader::number(std::string_view key, double fallback, Range range) {
  if (!has(key)) {
    note_asked(key);
    return fallback;
  }
  return number(key, range);
}

long ConfigReader::integer(std::string_view key, long lo, long hi) {
  const YamlNode& n = require(key);
  const double v = to_number(n, file_, key_path(key), Range::any());
  if (std::floor(v) != v || n.scalar.find_first_of(".eE") != std::string::npos) {
    fail(key, "expected a whole number, got '" + n.scalar + "'");
  }
  if (v < static_cast<double>(lo) || v > static_cast<double>(hi)) {
    fail(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + n.scalar);
  }
  return static_cast<long>(v);
}

long ConfigReader::integer(std::string_view key, long fallback, long lo, long hi) {
  if (!has(key)) {
    note_asked(key);
    return fallback;
  }
  return integer(key, lo, hi);
}

bool ConfigReader::boolean(std::string_view key, bool fallback) {
  if (!has(key)) {
    note_asked(key);
    return fallback;
  }
  const YamlNode& n = require(key);
  if (n.kind == YamlNode::Kind::kScalar && !n.quoted) {
    if (n.scalar == "true") return true;
    if (n.scalar == "false") return false;
  }
  fail(key, "expected true or false, got " + quote(n));
}

std::string ConfigReader::string(std::string_view key) {
  const YamlNode& n = require(key);
  if (n.kind != YamlNode::Kind::kScalar || n.scalar.empty()) {
    fail(key, "expected a non-empty string, got " + quote(n));
  }
  return n.scalar;
}

std::string ConfigReader::string(std::string_view key, std::string fallback) {
  if (!has(key)) {
    note_asked(key);
    return fallback;
  }
  return string(key);
}

std::string ConfigReader::choice(std::string_view key, std::string fallback,
                                 std::initializer_list<const char*> options) {
  const std::string v = string(key, std::move(fallback));
  std::string list;
  for (const char* o : options) {
    if (v == o) return v;
    list += list.empty() ? "" : ", ";
    list += o;
  }
  fail(key, "expected one of " + list + ", got '" + v + "'");
}

std::vector<double> ConfigReader::number_list(std::string_view key, std::size_t count, Range range) {
  const YamlNode& n = require(key);
  if (n.kind != YamlNode::Kind::kSequence)
    fail(key, std::string("expected a sequence of numbers, got ") + quote(n));
  if (count != 0 && n.items.size() != count) {
    fail(key, "expected " + std::to_string(count) + " numbers, got " + std::to_string(n.items.size()));
  }
  std::vector<double> out;
  out.reserve(n.items.size());
  for (std::size_t i = 0; i < n.items.size(); ++i) {
    out.push_back(to_number(n.items[i], file_, key_path(key) + "[" + std::to_string(i) + "]", range));
  }
  return out;
}

std::vector<std::string> ConfigReader::string_list(std::string_view key) {
  const YamlNode& n = require(key);
  if (n.kind != YamlNode::Kind::kSequence)
    fail(key, std::string("expected a sequence of strings, got ") + quote(n));
  std::vector<std::string> out;
  for (std::size_t i = 0; i < n.items.size(); ++i) {
    const YamlNode& item = n.items[i];
    if (item.kind != YamlNode::Kind::kScalar || item.scalar.empty()) {
      throw ConfigError(file_, item.line, key_path(key) + "[" + std::to_string(i) + "]",
                        "expected a string, got " + quote(item));
    }
    out.push_back(item.scalar);
  }
  return out;
}

ConfigReader ConfigReader::child(std::string_view key) {
  return ConfigReader(require(key), file_, key_path(key));
}

std::optional<ConfigReader> ConfigReader::optional_child(std::string_view key) {
  if (!has(key)) {
    note_asked(key);
    return std::nullopt;
  }
  return child(key);
}

std::vector<ConfigReader> ConfigReader::child_list(std::string_view key) {
  const YamlNode& n = require(key);
  if (n.kind != YamlNode::Kind::kSequence) fail(key, std::string("expected a sequence, got ") + quote(n));
  std::vector<ConfigReader> out;
  for (std::size_t i = 0; i < n.items.size(); ++i) {
    out.emplace_back(n.items[i], file_, key_path(key) + "[" + std::to_string(i) + "]");
  }
  return out;
}

const YamlNode* ConfigReader::raw(std::string_view key) {
  note_asked(key);
  return find(key);
}

void ConfigReader::finish() const {
  for (std::size_t i = 0; i < node_->map.size(); ++i) {
    if (used_[i]) continue;
    const std::string& k = node_->map[i].first;
    std::string what = "unknown key";
    std::string best;
    std::size_t best_d = 3;
    // The likeliest intended key is a near one that the mapping lacks (it was misspelt away).
    bool best_absent = false;
    for (const auto& a : asked_) {
      const std::size_t d = edit_distance(k, a);
      const bool absent = !has(a);
      if (d < best_d || (d == best_d && absent && !best_absent)) {
        best_d = d;
        best = a;
        best_absent = absent;
      }
    }
    if (!best.empty()) what += " (did you mean '" + best + "'?)";
    const YamlNode& v = node_->map[i].second;
    throw ConfigError(file_, v.key_line != 0 ? v.key_line : v.line, key_path(k), what);
  }
}

}  // namespace valved
