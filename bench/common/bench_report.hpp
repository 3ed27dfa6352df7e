#pragma once
/// The bench protocol: every benchmark executable takes `--json=FILE` and `--mode=full|quick`,
/// prints a readable table and writes its figures as a flat JSON map (name -> number) that
/// scripts/collect-bench merges into build/bench-results.json.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace bench {

struct Options {
  std::string json_path;  ///< empty: no file
  bool quick = false;     ///< --mode=quick: shorter runs
};

/// Consumes --json= and --mode= from argv (so Google Benchmark never sees them).
inline Options parse_options(int& argc, char** argv) {
  Options o;
  int out = 1;
  for (int i = 1; i < argc; ++i) {
    std::string_view a = argv[i];
    if (a.rfind("--json=", 0) == 0) {
      o.json_path = std::string(a.substr(7));
    } else if (a.rfind("--mode=", 0) == 0) {
      o.quick = a.substr(7) == "quick";
    } else {
      argv[out++] = argv[i];
    }
  }
  argc = out;
  return o;
}

/// Order statistic of a sample (q in [0,1]); sorts a copy.
inline double percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

/// Collected figures of one bench executable.
class Report {
 public:
  void set(const std::string& name, double value) { figures_[name] = value; }

  /// Prints the table and writes the JSON file when a path was given. Returns false on I/O error.
  bool finish(const Options& options) const {
    std::size_t width = 10;
    for (const auto& [k, v] : figures_) width = std::max(width, k.size());
    for (const auto& [k, v] : figures_) std::printf("%-*s  %.6g\n", static_cast<int>(width), k.c_str(), v);
    if (options.json_path.empty()) return true;
    std::FILE* f = std::fopen(options.json_path.c_str(), "w");
    if (f == nullptr) return false;
    std::fprintf(f, "{\n");
    std::size_t i = 0;
    for (const auto& [k, v] : figures_) {
      std::fprintf(f, "  \"%s\": %.9g%s\n", k.c_str(), std::isfinite(v) ? v : -1.0,
                   ++i < figures_.size() ? "," : "");
    }
    std::fprintf(f, "}\n");
    return std::fclose(f) == 0;
  }

 private:
  std::map<std::string, double> figures_;
};

}  // namespace bench
