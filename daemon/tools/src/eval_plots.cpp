#include "daemon/tools/eval_plots.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace valved {
namespace {

namespace fs = std::filesystem;

constexpr const char* kJointNames[7] = {"s0", "s1", "e0", "e1", "w0", "w1", "w2"};
constexpr const char* kAxisNames[3] = {"x", "y", "z"};
constexpr std::size_t kMaxReasonChars = 48;
/// More bars than this would not be readable at 800 px; the rest are summed into one bar.
constexpr std::size_t kMaxBars = 24;
constexpr int kMinBarSlots = 3;
/// State labels closer than this fraction of the time axis would overlap; only the line is drawn.
constexpr double kMinLabelGap = 0.012;
constexpr std::size_t kMaxCapturedOutput = std::size_t{64} * 1024;

/// A gnuplot single-quoted string: no escapes inside but '' for a quote; newlines would end it.
std::string gp_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'')
      out += "''";
    else if (c == '\n' || c == '\r')
      out += ' ';
    else
      out += c;
  }
  return out + "'";
}

/// A string column of a .dat file: gnuplot reads "..." as one field and has no escape for '"'.
std::string dat_quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) out += (c == '"') ? '\'' : (c == '\n' || c == '\r') ? ' ' : c;
  return out + "\"";
}

/// A number for gnuplot; it reads "NaN" as a missing point.
std::string num(double v) {
  if (!std::isfinite(v)) return "NaN";
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f << text;
  f.close();
  if (!f) throw PlotError("cannot write " + path.string() + ": " + std::strerror(errno));
}

void make_dir(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir, ec)) {
    throw PlotError("cannot create plot directory " + dir + ": " + (ec ? ec.message() : "not a directory"));
  }
}

/// gnuplot through PATH, as a shell would find it; empty when it is not there.
std::string find_gnuplot() {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return {};
  std::stringstream ss(path);
  std::string entry;
  while (std::getline(ss, entry, ':')) {
    if (entry.empty()) continue;
    std::string candidate = entry + "/gnuplot";
    std::error_code ec;
    if (::access(candidate.c_str(), X_OK) == 0 && fs::is_regular_file(candidate, ec)) return candidate;
  }
  return {};
}

bool has_png_magic(const fs::path& path) {
  static constexpr unsigned char kMagic[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::ifstream f(path, std::ios::binary);
  unsigned char b[8] = {};
  f.read(reinterpret_cast<char*>(b), sizeof b);
  return f.gcount() == 8 && std::memcmp(b, kMagic, 8) == 0;
}

/// Runs `gnuplot SCRIPT` in `dir` (the scripts name their files relative to it, so they re-plot
/// from there) and checks that it wrote `png`. fork/exec rather than system(): no shell to quote
/// the path for, and gnuplot's messages come back for the error.
void run_gnuplot(const fs::path& dir, const std::string& script, const std::string& png) {
  const std::string gnuplot = find_gnuplot();
  if (gnuplot.empty()) {
    throw PlotError(
        "gnuplot not found on PATH: install gnuplot-nox (make deps, or apt-get install gnuplot-nox)");
  }
  const fs::path png_path = dir / png;
  std::error_code ec;
  fs::remove(png_path, ec);  // a stale image must not pass for a new one

  int out[2];
  if (::pipe2(out, O_CLOEXEC) != 0) throw PlotError(std::string("pipe: ") + std::strerror(errno));
  const int devnull = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  // Everything the child needs is made before fork: between fork and exec only async-signal-safe
  // calls are allowed in a threaded process (valve-eval runs trials on threads).
  const std::string dir_s = dir.string();
  std::vector<char> arg0(gnuplot.begin(), gnuplot.end());
  arg0.push_back('\0');
  std::vector<char> arg1(script.begin(), script.end());
  arg1.push_back('\0');
  char* argv[] = {arg0.data(), arg1.data(), nullptr};

  const pid_t pid = ::fork();
  if (pid < 0) {
    const int e = errno;
    ::close(out[0]);
    ::close(out[1]);
    if (devnull >= 0) ::close(devnull);
    throw PlotError(std::string("fork: ") + std::strerror(e));
  }
  if (pid == 0) {
    if (::chdir(dir_s.c_str()) != 0) ::_exit(126);
    // stdin from /dev/null: a `pause` in an edited script must not wait on the terminal.
    if (devnull >= 0) ::dup2(devnull, 0);
    ::dup2(out[1], 1);
    ::dup2(out[1], 2);
    ::execv(argv[0], argv);
    ::_exit(127);
  }
  ::close(out[1]);
  if (devnull >= 0) ::close(devnull);
  std::string output;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(out[0], buf, sizeof buf);
    if (n > 0) {
      if (output.size() < kMaxCapturedOutput) output.append(buf, static_cast<std::size_t>(n));
    } else if (n == 0 || errno != EINTR) {
      break;
    }
  }
  ::close(out[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw PlotError(std::string("waitpid on gnuplot: ") + std::strerror(errno));
  }
  const fs::path script_path = dir / script;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    while (!output.empty() && (output.back() == '\n' || output.back() == ' ')) output.pop_back();
    if (output.size() > 600) output = "..." + output.substr(output.size() - 600);
    std::string how = WIFEXITED(status) ? "exit " + std::to_string(WEXITSTATUS(status))
                                        : "signal " + std::to_string(WTERMSIG(status));
    if (WIFEXITED(status) && WEXITSTATUS(status) == 126) how += ", cannot enter " + dir_s;
    if (WIFEXITED(status) && WEXITSTATUS(status) == 127) how += ", cannot run " + gnuplot;
    throw PlotError("gnuplot failed on " + script_path.string() + " (" + how + ")" +
                    (output.empty() ? "" : ": " + output));
  }
  if (!fs::is_regular_file(png_path, ec) || fs::file_size(png_path, ec) == 0 || ec) {
    throw PlotError("gnuplot ran " + script_path.string() + " but did not produce " + png_path.string());
  }
  if (!has_png_magic(png_path)) {
    throw PlotError("gnuplot ran " + script_path.string() + " but " + png_path.string() + " is not a PNG");
  }
}

/// Terminal and output of every script: pngcairo (antialiased) when this gnuplot has it, else
/// libgd's png. Enhanced text for the axis labels' subscripts; user text is marked noenhanced.
std::string preamble(const std::string& png, const PlotOptions& o) {
  const std::string size = std::to_string(o.width_px) + "," + std::to_string(o.height_px);
  std::string s;
  s +=
      "# Written by valved (daemon/tools/src/eval_plots.cpp). Re-plot from this directory: gnuplot THIS.gp\n";
  s += "if (strstrt(GPVAL_TERMINALS, ' pngcairo ') > 0) {\n";
  s += "  set terminal pngcairo size " + size + " enhanced font 'Sans,11' linewidth 1.2\n";
  s += "} else {\n";
  s += "  set terminal png size " + size + " enhanced\n";
  s += "}\n";
  s += "set encoding utf8\n";
  s += "set output " + gp_quote(png) + "\n";
  s += "set grid lt 1 lw 1 lc rgb '#e4e4e4'\n";
  s += "set border lc rgb '#444444'\n";
  s += "set key box opaque samplen 2 spacing 1.1\n";
  return s;
}

/// A figure with no data: its title and a message in the middle instead of empty axes.
std::string placeholder(const std::string& png, const PlotOptions& o, const std::string& title,
                        const std::string& message) {
  std::string s = preamble(png, o);
  s += "set title " + gp_quote(title) + " noenhanced font ',14'\n";
  s += "unset xtics\nunset ytics\nunset border\nunset grid\nunset key\n";
  s += "set label 1 " + gp_quote(message) + " at graph 0.5, graph 0.5 center font ',16' noenhanced\n";
  // A constant below the fixed range draws nothing and, unlike NaN, gives gnuplot no warning.
  s += "plot [0:1][0:1] -1 notitle\n";
  return s;
}

/// Fixed x range [t0, t1] of a panel; a single instant is widened so gnuplot accepts it.
std::string xrange(double t0, double t1) {
  if (!(t1 > t0)) {
    t0 -= 0.5;
    t1 += 0.5;
  }
  return "set xrange [" + num(t0) + ":" + num(t1) + "]\n";
}

/// The state changes inside [t0, t1]: dashed verticals (`with_labels`: and the state's name).
std::string transition_marks(const std::vector<std::pair<double, std::string>>& transitions, double t0,
                             double t1, bool with_labels) {
  // Boxed labels on an opaque white ground stay legible where they cross a curve.
  std::string s = "unset arrow\nunset label\nset style textbox opaque noborder margins 1,1\n";
  const double gap = kMinLabelGap * std::max(t1 - t0, 1e-9);
  double last_label = -1e300;
  int id = 1;
  for (const auto& [t, label] : transitions) {
    if (!std::isfinite(t) || t < t0 || t > t1) continue;
    s += "set arrow " + std::to_string(id) + " from " + num(t) + ", graph 0 to " + num(t) +
         ", graph 1 nohead back dt 2 lw 1 lc rgb '#777777'\n";
    if (with_labels && !label.empty() && t - last_label >= gap) {
      s +=
          "set label " + std::to_string(id) + " " + gp_quote(label) + " at " + num(t) +
          ", graph 0.985 rotate by 90 right offset 0.9,0 font ',9' tc rgb '#444444' boxed front noenhanced\n";
      last_label = t;
    }
    ++id;
  }
  return s;
}

/// The caller's transitions, or the changes of the ticks' state labels when it gave none.
std::vector<std::pair<double, std::string>> transitions_of(const TrialTrace& trace) {
  if (!trace.transitions.empty()) return trace.transitions;
  std::vector<std::pair<double, std::string>> out;
  const std::string* last = nullptr;
  for (const TraceSample& s : trace.ticks) {
    if (s.state.empty()) continue;
    if (last == nullptr || *last != s.state) out.emplace_back(s.t, s.state);
    last = &s.state;
  }
  return out;
}

/// Left and right margins fixed in screen units so stacked panels share one time axis.
constexpr const char* kStackedMargins =
    "set lmargin at screen 0.09\nset rmargin at screen 0.87\nset key outside right top vertical\n";

std::string trace_dat(const TrialTrace& trace) {
  std::string s = "# t_s e_p_x_m e_p_y_m e_p_z_m e_o_x e_o_y e_o_z";
  for (const char* field : {"u", "u_opt", "qdot"}) {
    for (const char* j : kJointNames) s += std::string(" ") + field + "_" + j + "_rad_s";
  }
  s += " state\n";
  for (const TraceSample& x : trace.ticks) {
    s += num(x.t);
    for (double v : x.e_p_m) s += " " + num(v);
    for (double v : x.e_o) s += " " + num(v);
    for (double v : x.u) s += " " + num(v);
    for (double v : x.u_opt) s += " " + num(v);
    for (double v : x.qdot) s += " " + num(v);
    s += " " + dat_quote(x.state.empty() ? "-" : x.state) + "\n";
  }
  return s;
}

// Columns of the trace .dat (1-based, as gnuplot counts).
constexpr int kColEp = 2;
constexpr int kColEo = 5;
constexpr int kColU = 8;
constexpr int kColUopt = 15;
constexpr int kColQdot = 22;

std::string errors_script(const std::string& png, const std::string& dat, const TrialTrace& trace,
                          const std::vector<std::pair<double, std::string>>& transitions,
                          const PlotOptions& o) {
  const double t0 = trace.ticks.front().t;
  const double t1 = trace.ticks.back().t;
  std::string s = preamble(png, o);
  s += kStackedMargins;
  s += "set multiplot layout 2,1 title " + gp_quote(trace.title + " - end-effector errors (Fig. 12)") +
       " noenhanced font ',14'\n";
  s += xrange(t0, t1);
  s += transition_marks(transitions, t0, t1, true);
  s += "set title 'position error e_p' font ',12'\n";
  s += "set ylabel 'e_p [m]'\nunset xlabel\n";
  s += "plot ";
  for (int k = 0; k < 3; ++k) {
    s += std::string(k ? ", \\\n     " : "") + gp_quote(dat) + " using 1:" + std::to_string(kColEp + k) +
         " with lines lw 1.5 title 'e_{p," + kAxisNames[k] + "}'";
  }
  s += "\n";
  s += transition_marks(transitions, t0, t1, false);
  s += "set title 'orientation error e_o (vector part of the quaternion error)' font ',12'\n";
  s += "set ylabel 'e_o [-]'\nset xlabel 'time [s]'\n";
  s += "plot ";
  for (int k = 0; k < 3; ++k) {
    s += std::string(k ? ", \\\n     " : "") + gp_quote(dat) + " using 1:" + std::to_string(kColEo + k) +
         " with lines lw 1.5 title 'e_{o," + kAxisNames[k] + "}'";
  }
  s += "\nunset multiplot\n";
  return s;
}

std::string joints_script(const std::string& png, const std::string& dat, const TrialTrace& trace,
                          const std::vector<std::pair<double, std::string>>& transitions,
                          const PlotOptions& o) {
  const double t0 = trace.ticks.front().t;
  const double t1 = trace.ticks.back().t;
  const bool has_u_opt = std::any_of(trace.ticks.begin(), trace.ticks.end(), [](const TraceSample& x) {
    return std::any_of(x.u_opt.begin(), x.u_opt.end(), [](double v) { return v != 0.0; });
  });
  // The legend's symbol of joint j is head + j + tail: "u_{" "}" reads u with subscript j.
  auto panel = [&](int first_col, const std::string& head, const std::string& tail) {
    std::string p = "plot ";
    for (int j = 0; j < 7; ++j) {
      p += j ? ", \\\n     " : "";
      p += gp_quote(dat) + " using 1:" + std::to_string(first_col + j) + " with lines lw 1.3 title '" + head +
           std::to_string(j + 1) + tail + " (" + kJointNames[j] + ")'";
    }
    return p + "\n";
  };
  std::string s = preamble(png, o);
  s += kStackedMargins;
  s += "set multiplot layout 2,1 title " + gp_quote(trace.title + " - joint control signals (Fig. 13)") +
       " noenhanced font ',14'\n";
  s += xrange(t0, t1);
  s += transition_marks(transitions, t0, t1, true);
  s += "set title 'DLS joint velocity command u' font ',12'\n";
  s += "set ylabel 'u [rad/s]'\nunset xlabel\n";
  s += panel(kColU, "u_{", "}");
  s += transition_marks(transitions, t0, t1, false);
  s += "set xlabel 'time [s]'\n";
  if (has_u_opt) {
    s += "set title 'joint-limit avoidance term u_{opt}' font ',12'\n";
    s += "set ylabel 'u_{opt} [rad/s]'\n";
    s += panel(kColUopt, "u_{opt,", "}");
  } else {
    s += "set title 'joint velocity sent to the arm (u_{opt} not recorded)' font ',12'\n";
    s += "set ylabel 'dq/dt [rad/s]'\n";
    s += panel(kColQdot, "dq_{", "}/dt");
  }
  s += "unset multiplot\n";
  return s;
}

std::string estimates_dat(const TrialTrace& trace) {
  std::string s =
      "# t_s err_x_mm err_y_mm err_z_mm err_norm_mm normal_error_deg p_est_x_m p_est_y_m p_est_z_m "
      "p_true_x_m p_true_y_m p_true_z_m (camera frame)\n";
  for (const EstimateSample& e : trace.estimates) {
    double d[3];
    for (int k = 0; k < 3; ++k) d[k] = 1000.0 * (e.p_est_m[k] - e.p_true_m[k]);
    s += num(e.t);
    for (double v : d) s += " " + num(v);
    s += " " + num(std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])) + " " + num(e.normal_error_deg);
    for (double v : e.p_est_m) s += " " + num(v);
    for (double v : e.p_true_m) s += " " + num(v);
    s += "\n";
  }
  return s;
}

std::string estimates_script(const std::string& png, const std::string& dat, const TrialTrace& trace,
                             const std::vector<std::pair<double, std::string>>& transitions,
                             const PlotOptions& o) {
  double t0 = trace.estimates.front().t;
  double t1 = t0;
  for (const EstimateSample& e : trace.estimates) {
    t0 = std::min(t0, e.t);
    t1 = std::max(t1, e.t);
  }
  // A little room either side so the first and last points are not on the border.
  const double pad = 0.02 * std::max(t1 - t0, 1.0);
  t0 -= pad;
  t1 += pad;
  std::string s = preamble(png, o);
  s += kStackedMargins;
  s += "set multiplot layout 2,1 title " +
       gp_quote(trace.title + " - hand-camera estimates against the truth, camera frame") +
       " noenhanced font ',14'\n";
  s += xrange(t0, t1);
  s += transition_marks(transitions, t0, t1, true);
  s += "set title 'valve position: estimate - truth' font ',12'\n";
  s += "set ylabel 'position error [mm]'\nunset xlabel\n";
  s += "plot ";
  for (int k = 0; k < 3; ++k) {
    s += std::string(k ? ", \\\n     " : "") + gp_quote(dat) + " using 1:" + std::to_string(2 + k) +
         " with linespoints pt 7 ps 0.6 lw 1.2 title '" + kAxisNames[k] + "'";
  }
  s += ", \\\n     " + gp_quote(dat) +
       " using 1:5 with linespoints pt 6 ps 0.7 lw 1.2 lc rgb '#333333' title '|error|'\n";
  s += transition_marks(transitions, t0, t1, false);
  s += "set title 'valve orientation: angle between estimated and true wheel normal' font ',12'\n";
  s += "set ylabel 'normal error [deg]'\nset xlabel 'time [s]'\nset yrange [0:*]\n";
  s += "plot " + gp_quote(dat) +
       " using 1:6 with linespoints pt 7 ps 0.6 lw 1.2 lc rgb '#8e44ad' title 'normal'\n";
  s += "unset multiplot\n";
  return s;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string run_title(long trials, long successes) {
  char b[160];
  const double pct = trials > 0 ? 100.0 * static_cast<double>(successes) / static_cast<double>(trials) : 0.0;
  std::snprintf(b, sizeof b, "%ld of %ld trials succeeded (%.1f %%)", successes, trials, pct);
  return b;
}

void write_one(const fs::path& dir, const std::string& name, const std::string& script, PlotFiles& files) {
  const std::string gp = name + ".gp";
  write_file(dir / gp, script);
  run_gnuplot(dir, gp, name + ".png");
  files.pngs.push_back((dir / (name + ".png")).string());
  files.scripts.push_back((dir / gp).string());
}

void check_options(const PlotOptions& o) {
  if (o.width_px < 200 || o.height_px < 150 || o.width_px > 10000 || o.height_px > 10000) {
    throw PlotError("plot size " + std::to_string(o.width_px) + "x" + std::to_string(o.height_px) +
                    " px: must be within 200x150 .. 10000x10000");
  }
}

}  // namespace

std::string shorten_label(const std::string& reason, std::size_t max_chars) {
  if (reason.size() <= max_chars) return reason;
  if (max_chars <= 3) return reason.substr(0, max_chars);
  const std::size_t keep = max_chars - 3;
  std::size_t cut = reason.rfind(' ', keep);
  // No space in the second half: a word boundary would throw too much away; cut mid-word.
  if (cut == std::string::npos || cut < keep / 2) cut = keep;
  std::string out = reason.substr(0, cut);
  while (!out.empty() && (out.back() == ' ' || out.back() == ',' || out.back() == ';' || out.back() == ':')) {
    out.pop_back();
  }
  return out + "...";
}

std::string reason_kind(const std::string& reason) {
  std::string out;
  const std::size_t n = reason.size();
  auto word = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  for (std::size_t i = 0; i < n;) {
    // A number is a token of its own: "12.0" and "-3" are, the 1 of "A1" and the 0 of "s0" are not.
    std::size_t j = i;
    if ((reason[j] == '-' || reason[j] == '+') && j + 1 < n) ++j;
    const bool starts =
        (i == 0 || !word(reason[i - 1])) && j < n && std::isdigit(static_cast<unsigned char>(reason[j]));
    if (starts) {
      while (j < n && std::isdigit(static_cast<unsigned char>(reason[j]))) ++j;
      if (j + 1 < n && reason[j] == '.' && std::isdigit(static_cast<unsigned char>(reason[j + 1]))) {
        ++j;
        while (j < n && std::isdigit(static_cast<unsigned char>(reason[j]))) ++j;
      }
      if (j == n || !word(reason[j])) {
        out += '#';
        i = j;
        continue;
      }
    }
    out += reason[i++];
  }
  return out;
}

PlotFiles write_trial_plots(const std::string& dir, const std::string& stem, const TrialTrace& trace,
                            const PlotOptions& options) {
  if (stem.empty() || stem.find('/') != std::string::npos) {
    throw PlotError("plot stem '" + stem + "': must be a non-empty file name without '/'");
  }
  check_options(options);
  make_dir(dir);
  const fs::path d(dir);
  const auto transitions = transitions_of(trace);
  const std::string title = trace.title.empty() ? stem : trace.title;
  PlotFiles files;

  const std::string trace_name = stem + "-trace.dat";
  write_file(d / trace_name, trace_dat(trace));
  const std::string errors = stem + "-errors";
  const std::string joints = stem + "-joints";
  if (trace.ticks.empty()) {
    write_one(
        d, errors,
        placeholder(errors + ".png", options, title + " - end-effector errors", "no control ticks recorded"),
        files);
    write_one(d, joints,
              placeholder(joints + ".png", options, title + " - joint control signals",
                          "no control ticks recorded"),
              files);
  } else {
    TrialTrace titled = trace;
    titled.title = title;
    titled.estimates.clear();
    write_one(d, errors, errors_script(errors + ".png", trace_name, titled, transitions, options), files);
    write_one(d, joints, joints_script(joints + ".png", trace_name, titled, transitions, options), files);
  }

  const std::string est_dat = stem + "-estimates.dat";
  write_file(d / est_dat, estimates_dat(trace));
  const std::string est = stem + "-estimates";
  if (trace.estimates.empty()) {
    write_one(d, est,
              placeholder(est + ".png", options, title + " - hand-camera estimates",
                          "no hand-camera estimates in this trial"),
              files);
  } else {
    TrialTrace titled;
    titled.title = title;
    titled.estimates = trace.estimates;
    write_one(d, est, estimates_script(est + ".png", est_dat, titled, transitions, options), files);
  }
  return files;
}

PlotFiles write_run_plots(const std::string& dir, const std::map<std::string, long>& failures_by_reason,
                          long trials, long successes, const std::vector<RunEstimate>& estimates,
                          const PlotOptions& options) {
  check_options(options);
  make_dir(dir);
  const fs::path d(dir);
  PlotFiles files;
  const std::string summary = run_title(trials, successes);

  // Failures: reasons that differ only in their numbers ("turned 12.0 deg, asked 90.0 deg") share a
  // bar, or a run's failures would scatter over as many bars as they have values. The most
  // frequent on top; past kMaxBars the rest become one "other" bar.
  struct Bar {
    std::string label;  // the reason itself when the bar has one, else its kind
    long count = 0;
    long variants = 0;
  };
  std::map<std::string, Bar> by_kind;
  std::string raw_lines;
  long failed = 0;
  for (const auto& [reason, count] : failures_by_reason) {
    if (count <= 0) continue;
    Bar& b = by_kind[reason_kind(reason)];
    b.label = ++b.variants == 1 ? reason : reason_kind(reason);
    b.count += count;
    failed += count;
    raw_lines += "# " + std::to_string(count) + " " + dat_quote(reason) + "\n";
  }
  std::vector<Bar> bars;
  bars.reserve(by_kind.size());
  for (auto& [kind, b] : by_kind) bars.push_back(b);
  std::stable_sort(bars.begin(), bars.end(), [](const Bar& a, const Bar& b) { return a.count > b.count; });
  if (bars.size() > kMaxBars) {
    Bar rest;
    for (std::size_t i = kMaxBars - 1; i < bars.size(); ++i) {
      rest.count += bars[i].count;
      rest.variants += bars[i].variants;
    }
    rest.label = "other (" + std::to_string(bars.size() - (kMaxBars - 1)) + " kinds of reason)";
    bars.resize(kMaxBars - 1);
    bars.push_back(rest);
  }
  {
    std::string dat =
        "# y count variants label  (y: bar position, the most frequent on top; reasons differing only in\n"
        "# their numbers, '#', share a bar)\n";
    std::size_t longest = 0;
    long most = 0;
    const int n = static_cast<int>(bars.size());
    const int slots = n;
    // Fewer than kMinBarSlots bars are drawn thinner, so that one bar is not a slab across the figure.
    const double half_height = 0.35 * std::min(1.0, static_cast<double>(n) / kMinBarSlots);
    for (int i = 0; i < n; ++i) {
      const std::string label = shorten_label(bars[i].label, kMaxReasonChars);
      longest = std::max(longest, label.size());
      most = std::max(most, bars[i].count);
      dat += std::to_string(slots - 1 - i) + " " + std::to_string(bars[i].count) + " " +
             std::to_string(bars[i].variants) + " " + dat_quote(label) + "\n";
    }
    dat += "# the reasons as given: count reason\n" + raw_lines;
    write_file(d / "failures.dat", dat);
    const std::string title = "Failures by reason: " + summary;
    std::string script;
    if (bars.empty()) {
      script = placeholder("failures.png", options, title, "no failures: " + summary);
    } else {
      // Room on the left for the longest label at the tics' font (about 7 px a character).
      const double lmargin =
          std::clamp((24.0 + 7.0 * static_cast<double>(longest)) / options.width_px, 0.08, 0.6);
      script = preamble("failures.png", options);
      script += "set title " + gp_quote(title + "; " + std::to_string(failed) + " failed commands") +
                " noenhanced font ',14'\n";
      script += "unset key\nunset grid\nset grid xtics lt 1 lw 1 lc rgb '#d0d0d0'\n";
      script += "set lmargin at screen " + num(lmargin) + "\nset rmargin at screen 0.95\n";
      script += "set ytics noenhanced scale 0 font ',10'\n";
      script += "set yrange [-0.6:" + num(slots - 0.4) + "]\n";
      // Room right of the longest bar for its count and "(N variants)".
      script += "set xrange [0:" + num(std::max(1.0, 1.2 * static_cast<double>(most))) + "]\n";
      if (most <= 10) script += "set xtics 1\n";
      script += "set format x '%.0f'\nset xlabel 'failed commands'\n";
      script += "set style fill solid 0.85 border lc rgb '#7b241c'\n";
      script += "plot 'failures.dat' using ($2/2):1:($2/2):(" + num(half_height) +
                "):yticlabels(4) with boxxyerror lc rgb '#c0392b', "
                "\\\n";
      script +=
          "     '' using 2:1:($3 > 1 ? sprintf(' %d (%d variants)', $2, $3) : sprintf(' %d', $2)) "
          "with labels left font ',10'\n";
    }
    write_one(d, "failures", script, files);
  }

  {
    std::string dat = "# trial position_error_mm normal_error_deg success\n";
    long last_trial = std::max(trials, 1L);
    long failures = 0;
    std::vector<double> pos, nrm;
    for (const RunEstimate& e : estimates) {
      dat += std::to_string(e.trial) + " " + num(e.position_error_mm) + " " + num(e.normal_error_deg) + " " +
             (e.success ? "1" : "0") + "\n";
      last_trial = std::max(last_trial, e.trial);
      failures += e.success ? 0 : 1;
      pos.push_back(e.position_error_mm);
      nrm.push_back(e.normal_error_deg);
    }
    write_file(d / "estimates.dat", dat);
    const std::string title = "Estimation errors over the run (Fig. 14): " + summary;
    std::string script;
    if (estimates.empty()) {
      script = placeholder("estimates.png", options, title, "no filtered estimates in this run");
    } else {
      const bool any_ok = failures < static_cast<long>(estimates.size());
      // Only the clauses with points: a clause whose every point is filtered out makes gnuplot warn.
      auto panel = [&](int col, const std::string& what, double med) {
        char m[96];
        std::snprintf(m, sizeof m, "median %.2f %s", med, what.c_str());
        std::string p = "plot ";
        std::string sep;
        if (any_ok) {
          p += "'estimates.dat' using 1:($4 == 1 ? $" + std::to_string(col) +
               " : NaN) with impulses lw 1.5 lc rgb '#85c1e9' notitle, \\\n     '' using 1:($4 == 1 ? $" +
               std::to_string(col) + " : NaN) with points pt 7 ps 0.9 lc rgb '#2e86c1' title 'succeeded'";
          sep = ", \\\n     ";
        }
        if (failures > 0) {
          p += sep + "'estimates.dat' using 1:($4 == 0 ? $" + std::to_string(col) +
               " : NaN) with impulses lw 1.5 lc rgb '#e6b0aa' notitle, \\\n     '' using 1:($4 == 0 ? $" +
               std::to_string(col) + " : NaN) with points pt 9 ps 1.8 lc rgb '#c0392b' title 'failed'";
          sep = ", \\\n     ";
        }
        p += sep + num(med) + " with lines dt 2 lw 1.2 lc rgb '#555555' title " + gp_quote(m) + "\n";
        return p;
      };
      script = preamble("estimates.png", options);
      script += kStackedMargins;
      script += "set multiplot layout 2,1 title " + gp_quote(title) + " noenhanced font ',14'\n";
      script += "set xrange [0.5:" + num(static_cast<double>(last_trial) + 0.5) + "]\n";
      if (last_trial <= 30) script += "set xtics 1\n";
      script += "set rmargin at screen 0.82\n";
      script += "set format x '%.0f'\nset yrange [0:*]\nset offsets 0, 0, graph 0.08, 0\nset samples 2\n";
      script += "set title 'valve position: |filtered estimate - truth|, camera frame' font ',12'\n";
      script += "set ylabel 'position error [mm]'\nunset xlabel\n";
      script += panel(2, "mm", median(pos));
      script += "set title 'valve orientation: angle between estimated and true wheel normal' font ',12'\n";
      script += "set ylabel 'normal error [deg]'\nset xlabel 'trial'\n";
      script += panel(3, "deg", median(nrm));
      script += "unset multiplot\n";
    }
    write_one(d, "estimates", script, files);
  }
  return files;
}

PlotFiles write_condition_plots(const std::string& dir, const std::vector<ConditionBin>& bins, long trials,
                                long successes, const PlotOptions& options) {
  check_options(options);
  make_dir(dir);
  const fs::path d(dir);
  PlotFiles files;
  const std::string title = "Success by condition: " + run_title(trials, successes);
  // One .dat block per condition (gnuplot's index), bins in order: x rate trials label.
  std::vector<std::string> order;
  for (const ConditionBin& b : bins) {
    if (order.empty() || order.back() != b.condition) order.push_back(b.condition);
  }
  std::string dat = "# blocks by condition (gnuplot index): x success_rate trials bin\n";
  for (std::size_t k = 0; k < order.size(); ++k) {
    dat += "# " + order[k] + "\n";
    int x = 0;
    for (const ConditionBin& b : bins) {
      if (b.condition != order[k]) continue;
      const double rate = b.trials > 0 ? static_cast<double>(b.successes) / b.trials : 0.0;
      dat += std::to_string(x++) + " " + num(rate) + " " + std::to_string(b.trials) + " " + dat_quote(b.bin) +
             "\n";
    }
    dat += "\n\n";
  }
  write_file(d / "by_condition.dat", dat);
  std::string script;
  if (order.empty()) {
    script = placeholder("by_condition.png", options, title, "no trial with known conditions");
  } else {
    script = preamble("by_condition.png", options);
    const int cols = 3, rows = static_cast<int>((order.size() + 2) / 3);
    script += "set multiplot layout " + std::to_string(rows) + "," + std::to_string(cols) + " title " +
              gp_quote(title) + " noenhanced font ',14'\n";
    script +=
        "unset key\nset yrange [0:1.12]\nset ytics 0.2\nset style fill solid 0.85 border lc rgb '#1b4f72'\n";
    script += "set xtics noenhanced rotate by -30 font ',9'\nset ylabel 'success rate'\n";
    for (std::size_t k = 0; k < order.size(); ++k) {
      script += "set title " + gp_quote(order[k]) + " noenhanced font ',12'\n";
      script += "plot 'by_condition.dat' index " + std::to_string(k) +
                " using 1:2:(0.7):xticlabels(4) with boxes lc rgb '#2e86c1', \\\n     '' index " +
                std::to_string(k) + " using 1:($2 + 0.04):(sprintf('n=%d', $3)) with labels font ',8'\n";
    }
    script += "unset multiplot\n";
  }
  write_one(d, "by_condition", script, files);
  return files;
}

}  // namespace valved
