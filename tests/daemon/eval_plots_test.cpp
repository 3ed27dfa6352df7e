// valve-eval's figures (issue 19) from synthetic traces shaped like the paper's Figs. 12-14: each
// PNG must exist, be a PNG and have the size asked for; a missing gnuplot must say so.
#include "daemon/tools/eval_plots.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

namespace {

namespace fs = std::filesystem;

/// A fresh directory per test, removed afterwards unless VALVED_KEEP_PLOTS is set (to look at them).
class EvalPlots : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "valved_eval_plots_XXXXXX").string();
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override {
    if (std::getenv("VALVED_KEEP_PLOTS") != nullptr) {
      std::printf("plots kept in %s\n", dir_.c_str());
      return;
    }
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string dir_;
};

struct PngInfo {
  bool magic = false;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::uintmax_t bytes = 0;
};

/// The signature and the IHDR chunk, which a PNG must carry first: width and height big-endian.
PngInfo read_png(const std::string& path) {
  PngInfo info;
  std::ifstream f(path, std::ios::binary);
  unsigned char b[24] = {};
  f.read(reinterpret_cast<char*>(b), sizeof b);
  if (f.gcount() != 24) return info;
  static constexpr unsigned char kMagic[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  info.magic = std::equal(kMagic, kMagic + 8, b) && std::equal(b + 12, b + 16, "IHDR");
  auto be32 = [&](int o) {
    return (std::uint32_t{b[o]} << 24) | (std::uint32_t{b[o + 1]} << 16) | (std::uint32_t{b[o + 2]} << 8) |
           std::uint32_t{b[o + 3]};
  };
  info.width = be32(16);
  info.height = be32(20);
  info.bytes = fs::file_size(path);
  return info;
}

void expect_png(const std::string& path, const valved::PlotOptions& o) {
  SCOPED_TRACE(path);
  ASSERT_TRUE(fs::is_regular_file(path));
  const PngInfo png = read_png(path);
  EXPECT_TRUE(png.magic);
  EXPECT_EQ(png.width, static_cast<std::uint32_t>(o.width_px));
  EXPECT_EQ(png.height, static_cast<std::uint32_t>(o.height_px));
  // A blank image of this size compresses to a few kB; axes, text and curves make it larger.
  EXPECT_GT(png.bytes, 8000u);
  EXPECT_LT(png.bytes, 5u * 1000 * 1000);
}

/// One command's worth of 20 ms ticks: each step starts a new target, so e_p and e_o jump and
/// decay exponentially as in Fig. 12; the joints ring down as in Fig. 13.
valved::TrialTrace synthetic_trace() {
  constexpr unsigned kSeed = 19;
  std::mt19937 rng(kSeed);
  std::normal_distribution<double> noise(0.0, 1.0);
  valved::TrialTrace trace;
  trace.title = "trial 3 (seed 19): left/a cw 90 deg";
  const std::pair<double, const char*> steps[] = {
      {0.0, "arm_search"}, {4.0, "zoom"},      {8.0, "pose_estimation"},
      {11.0, "alignment"}, {18.0, "approach"}, {23.0, "turn"},
      {29.0, "retract"},   {33.0, "return"},   {40.0, "idle"}};
  for (const auto& [t, name] : steps) trace.transitions.emplace_back(t, name);
  const double e_p0[3] = {0.12, -0.08, 0.05};
  const double e_o0[3] = {0.10, 0.04, -0.07};
  int step = 0;
  for (int k = 0; k <= 2100; ++k) {
    const double t = 0.02 * k;
    while (step + 1 < static_cast<int>(std::size(steps)) && t >= steps[step + 1].first) ++step;
    const double since = t - steps[step].first;
    const double scale = 1.0 / (1.0 + 0.5 * step);
    const double decay = std::exp(-since / 1.2);
    valved::TraceSample s;
    s.t = t;
    for (int i = 0; i < 3; ++i) {
      s.e_p_m[i] = scale * e_p0[i] * decay;
      s.e_o[i] = scale * e_o0[i] * decay;
    }
    for (int j = 0; j < 7; ++j) {
      s.u[j] = 0.4 * scale * decay * std::sin(1.3 * since + 0.9 * j);
      s.u_opt[j] = 0.05 * scale * decay * std::cos(0.8 * since + 0.5 * j);
      s.qdot[j] = s.u[j] + s.u_opt[j];
    }
    s.state = steps[step].second;
    trace.ticks.push_back(s);
  }
  // Hand-camera estimates during pose estimation, at 15 Hz, a few mm off.
  for (double t = 8.0; t < 11.0; t += 1.0 / 15.0) {
    valved::EstimateSample e;
    e.t = t;
    e.p_true_m = {0.01, -0.02, 0.30};
    for (int i = 0; i < 3; ++i) e.p_est_m[i] = e.p_true_m[i] + 0.002 * noise(rng) + (i == 2 ? 0.004 : 0.0);
    e.normal_error_deg = std::abs(1.5 + 0.6 * noise(rng));
    trace.estimates.push_back(e);
  }
  return trace;
}

TEST_F(EvalPlots, WritesTheThreeTrialFiguresWithTheirDataAndScripts) {
  const valved::PlotOptions options;
  const valved::PlotFiles files = valved::write_trial_plots(dir_, "trial-003", synthetic_trace(), options);
  ASSERT_EQ(files.pngs.size(), 3u);
  EXPECT_EQ(files.pngs[0], (fs::path(dir_) / "trial-003-errors.png").string());
  EXPECT_EQ(files.pngs[1], (fs::path(dir_) / "trial-003-joints.png").string());
  EXPECT_EQ(files.pngs[2], (fs::path(dir_) / "trial-003-estimates.png").string());
  for (const std::string& png : files.pngs) expect_png(png, options);
  ASSERT_EQ(files.scripts.size(), 3u);
  for (const std::string& gp : files.scripts) EXPECT_TRUE(fs::is_regular_file(gp)) << gp;
  // The data stays beside the images, so a user can re-plot them.
  EXPECT_GT(fs::file_size(fs::path(dir_) / "trial-003-trace.dat"), 100000u);
  EXPECT_TRUE(fs::is_regular_file(fs::path(dir_) / "trial-003-estimates.dat"));
}

TEST_F(EvalPlots, HonoursTheSizeAskedFor) {
  const valved::PlotOptions options{800, 600};
  const valved::PlotFiles files = valved::write_trial_plots(dir_, "small", synthetic_trace(), options);
  for (const std::string& png : files.pngs) expect_png(png, options);
}

TEST_F(EvalPlots, PlotsTheSentVelocitiesWhenUoptIsNotKnownAndStatesWhenNoTransitionsAreGiven) {
  valved::TrialTrace trace = synthetic_trace();
  for (auto& s : trace.ticks) s.u_opt.fill(0.0);
  trace.transitions.clear();
  const valved::PlotFiles files = valved::write_trial_plots(dir_, "noopt", trace);
  for (const std::string& png : files.pngs) expect_png(png, {});
  std::ifstream gp(fs::path(dir_) / "noopt-joints.gp");
  const std::string script((std::istreambuf_iterator<char>(gp)), std::istreambuf_iterator<char>());
  EXPECT_NE(script.find("u_{opt} not recorded"), std::string::npos);
  std::ifstream gp2(fs::path(dir_) / "noopt-errors.gp");
  const std::string errors((std::istreambuf_iterator<char>(gp2)), std::istreambuf_iterator<char>());
  EXPECT_NE(errors.find("'pose_estimation'"), std::string::npos);
}

TEST_F(EvalPlots, AnEmptyTraceStillGivesFiguresSayingSo) {
  valved::TrialTrace trace;
  trace.title = "trial 9: nothing recorded";
  const valved::PlotFiles files = valved::write_trial_plots(dir_, "empty", trace);
  ASSERT_EQ(files.pngs.size(), 3u);
  for (const std::string& png : files.pngs) {
    SCOPED_TRACE(png);
    EXPECT_TRUE(read_png(png).magic);
  }
}

TEST_F(EvalPlots, WritesTheRunFiguresForThreeReasonsAndForNone) {
  std::map<std::string, long> failures = {
      {"turned 12.0 deg, asked 90.0 deg", 3},
      {"hand 0.123 m from the looking position or not at rest", 1},
      {"not finished within 600.000000 s of simulated time (the machine was still in turn)", 2}};
  std::vector<valved::RunEstimate> estimates;
  std::mt19937 rng(14);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (long trial = 1; trial <= 20; ++trial) {
    estimates.push_back({trial, 2.0 + 3.0 * u(rng), 0.5 + 2.0 * u(rng), trial != 18});
  }
  const valved::PlotOptions options;
  const valved::PlotFiles files =
      valved::write_run_plots(dir_ + "/run", failures, 20, 17, estimates, options);
  ASSERT_EQ(files.pngs.size(), 2u);
  EXPECT_EQ(files.pngs[0], (fs::path(dir_) / "run" / "failures.png").string());
  EXPECT_EQ(files.pngs[1], (fs::path(dir_) / "run" / "estimates.png").string());
  for (const std::string& png : files.pngs) expect_png(png, options);

  const valved::PlotFiles none = valved::write_run_plots(dir_ + "/clean", {}, 20, 20, estimates, options);
  ASSERT_EQ(none.pngs.size(), 2u);
  for (const std::string& png : none.pngs) {
    SCOPED_TRACE(png);
    const PngInfo info = read_png(png);
    EXPECT_TRUE(info.magic);
    EXPECT_EQ(info.width, 1200u);
    EXPECT_EQ(info.height, 800u);
  }
  std::ifstream gp(fs::path(dir_) / "clean" / "failures.gp");
  const std::string script((std::istreambuf_iterator<char>(gp)), std::istreambuf_iterator<char>());
  EXPECT_NE(script.find("no failures: 20 of 20 trials succeeded"), std::string::npos);

  // Nothing estimated (every trial failed before step 4) still gives both figures.
  EXPECT_EQ(valved::write_run_plots(dir_ + "/blind", failures, 3, 0, {}, options).pngs.size(), 2u);
}

TEST_F(EvalPlots, ReasonsDifferingOnlyInTheirNumbersShareABar) {
  const std::map<std::string, long> failures = {{"turned 12.0 deg, asked 90.0 deg", 2},
                                                {"turned 45.5 deg, asked 90.0 deg", 1},
                                                {"turned -3 deg, asked 180.0 deg", 1},
                                                {"3 collision(s)", 1}};
  const valved::PlotFiles files = valved::write_run_plots(dir_, failures, 10, 6, {}, {});
  expect_png(files.pngs[0], {});
  std::ifstream dat(fs::path(dir_) / "failures.dat");
  const std::string text((std::istreambuf_iterator<char>(dat)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find(" 4 3 \"turned # deg, asked # deg\""), std::string::npos) << text;
  EXPECT_NE(text.find(" 1 1 \"3 collision(s)\""), std::string::npos) << text;
}

TEST_F(EvalPlots, ManyKindsOfReasonAreCappedIntoAnOtherBar) {
  std::map<std::string, long> failures;
  for (int i = 0; i < 30; ++i) failures["step_" + std::to_string(i) + " timed out"] = 1 + i % 3;
  const valved::PlotFiles files = valved::write_run_plots(dir_, failures, 200, 170, {}, {});
  expect_png(files.pngs[0], {});
  std::ifstream dat(fs::path(dir_) / "failures.dat");
  const std::string text((std::istreambuf_iterator<char>(dat)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"other (7 kinds of reason)\""), std::string::npos) << text;
}

TEST(ReasonKind, ReplacesStandaloneNumbersOnly) {
  EXPECT_EQ(valved::reason_kind("turned 12.0 deg, asked -90 deg"), "turned # deg, asked # deg");
  EXPECT_EQ(valved::reason_kind("hand 0.123 m from p_l; joint s0 at 1.5"),
            "hand # m from p_l; joint s0 at #");
  EXPECT_EQ(valved::reason_kind("assumption A1 broken (2 valves)"), "assumption A1 broken (# valves)");
}

TEST(ShortenLabel, CutsLongReasonsAtAWordBoundary) {
  EXPECT_EQ(valved::shorten_label("3 collision(s)", 48), "3 collision(s)");
  const std::string s = valved::shorten_label("hand 0.123 m from the looking position or not at rest", 30);
  EXPECT_LE(s.size(), 30u);
  EXPECT_EQ(s, "hand 0.123 m from the...");
  EXPECT_EQ(valved::shorten_label("abcdefghijklmnopqrstuvwxyz", 10), "abcdefg...");
}

/// PATH swapped for the scope of a test, so a fake or no gnuplot is found; restored after.
class ScopedPath {
 public:
  explicit ScopedPath(const std::string& path) {
    const char* old = std::getenv("PATH");
    had_ = old != nullptr;
    if (had_) saved_ = old;
    ::setenv("PATH", path.c_str(), 1);
  }
  ~ScopedPath() {
    if (had_)
      ::setenv("PATH", saved_.c_str(), 1);
    else
      ::unsetenv("PATH");
  }

 private:
  bool had_ = false;
  std::string saved_;
};

/// A directory holding an executable `gnuplot` that runs `body` (a /bin/sh script).
std::string fake_gnuplot_dir(const std::string& parent, const std::string& body) {
  const fs::path d = fs::path(parent) / "fake-bin";
  fs::create_directories(d);
  {
    std::ofstream f(d / "gnuplot");
    f << "#!/bin/sh\n" << body << "\n";
  }
  fs::permissions(d / "gnuplot", fs::perms::owner_all);
  return d.string();
}

std::string plot_error_of(const std::string& dir) {
  try {
    valved::write_trial_plots(dir, "t", synthetic_trace());
  } catch (const valved::PlotError& e) {
    return e.what();
  }
  return "(no PlotError)";
}

TEST_F(EvalPlots, AMissingGnuplotIsAPlotErrorSayingWhatToInstall) {
  const std::string empty_dir = dir_ + "/empty-path";
  fs::create_directories(empty_dir);
  std::string message;
  {
    ScopedPath path(empty_dir);
    message = plot_error_of(dir_);
  }
  EXPECT_NE(message.find("gnuplot not found"), std::string::npos) << message;
  EXPECT_NE(message.find("gnuplot-nox"), std::string::npos) << message;
}

TEST_F(EvalPlots, AFailingGnuplotIsAPlotErrorWithItsExitCodeAndMessage) {
  std::string message;
  {
    ScopedPath path(fake_gnuplot_dir(dir_, "echo \"line 3: undefined variable: foo\" >&2; exit 3"));
    message = plot_error_of(dir_);
  }
  EXPECT_NE(message.find("exit 3"), std::string::npos) << message;
  EXPECT_NE(message.find("undefined variable: foo"), std::string::npos) << message;
  EXPECT_NE(message.find("t-errors.gp"), std::string::npos) << message;
}

TEST_F(EvalPlots, AGnuplotThatWritesNoImageIsAPlotError) {
  // A stale image from an earlier run must not pass for the new one.
  { std::ofstream(fs::path(dir_) / "t-errors.png") << "old"; }
  std::string message;
  {
    ScopedPath path(fake_gnuplot_dir(dir_, "exit 0"));
    message = plot_error_of(dir_);
  }
  EXPECT_NE(message.find("did not produce"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(fs::path(dir_) / "t-errors.png"));
}

TEST_F(EvalPlots, QuotesAndNewlinesInATitleDoNotBreakTheScript) {
  valved::TrialTrace trace = synthetic_trace();
  trace.title = "it's \"quoted\" & {braced}_under\nand a newline";
  trace.ticks[10].state = "odd \"state\"";
  EXPECT_NO_THROW(valved::write_trial_plots(dir_, "quoted", trace));
}

TEST_F(EvalPlots, RejectsABadStemOrSize) {
  EXPECT_THROW(valved::write_trial_plots(dir_, "a/b", synthetic_trace()), valved::PlotError);
  EXPECT_THROW(valved::write_trial_plots(dir_, "", synthetic_trace()), valved::PlotError);
  EXPECT_THROW(valved::write_trial_plots(dir_, "tiny", synthetic_trace(), {10, 10}), valved::PlotError);
}

}  // namespace
