#pragma once
/// valved::write_trial_plots / write_run_plots: the PNG figures of `valve-eval --plots DIR`, after
/// Figs. 12-14 of the paper (issue 19). The data model is plain std types, filled by whoever holds
/// a trial's trace; nothing here knows the control core or the simulator. Each figure is written as
/// whitespace-separated .dat files plus a gnuplot script beside its PNG, so a user can edit and
/// re-plot it (`cd DIR && gnuplot STEM-errors.gp`). Needs `gnuplot` on PATH (Debian: gnuplot-nox,
/// installed by `make deps`). Not for the control thread: allocates, writes files, runs a process.

#include <array>
#include <cstddef>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "daemon/tools/condition_table.hpp"

namespace valved {

/// A figure could not be made: gnuplot missing or failing, a file not written, a PNG not produced.
class PlotError : public std::runtime_error {
 public:
  explicit PlotError(const std::string& what) : std::runtime_error(what) {}
};

/// The active arm at one control tick (20 ms), in the base frame.
struct TraceSample {
  double t = 0.0;                 ///< simulated time [s]
  std::array<double, 3> e_p_m{};  ///< position error e_p = p_d - p [m], Fig. 12(a)
  std::array<double, 3> e_o{};    ///< orientation error: vector part of the error quaternion, Fig. 12(b)
  std::array<double, 7> u{};      ///< joint velocity command of the DLS law [rad/s], Fig. 13(a)
  std::array<double, 7> u_opt{};  ///< joint-limit avoidance term [rad/s], Fig. 13(b); all zero: not known
  std::array<double, 7> qdot{};   ///< joint velocity sent to the arm [rad/s]; plotted when u_opt is not known
  std::string state;              ///< the machine's state name ("approach"); may be empty
};

/// One hand-camera pose measurement against the truth, both in the camera frame.
struct EstimateSample {
  double t = 0.0;                   ///< simulated time of the frame [s]
  std::array<double, 3> p_est_m{};  ///< estimated valve centre [m]
  std::array<double, 3> p_true_m{};
  double normal_error_deg = 0.0;  ///< angle between the estimated and the true wheel normal [deg]
};

/// Everything one trial's figures show.
struct TrialTrace {
  std::string title;               ///< figure title, e.g. "trial 3 (seed 12): left/a cw 90 deg"
  std::vector<TraceSample> ticks;  ///< in time order
  std::vector<EstimateSample> estimates;
  /// (time [s], label) of state changes, drawn as vertical markers; empty: taken from the changes
  /// of TraceSample::state.
  std::vector<std::pair<double, std::string>> transitions;
};

/// One judged command's filtered estimate over a run, Fig. 14.
struct RunEstimate {
  long trial = 0;                  ///< 1-based trial number (the x axis)
  double position_error_mm = 0.0;  ///< filtered estimate vs truth, camera frame
  double normal_error_deg = 0.0;
  bool success = false;  ///< the command succeeded; failures are highlighted
};

/// Size of every image written [px].
struct PlotOptions {
  int width_px = 1200;
  int height_px = 800;
};

/// What a call wrote: the paths (DIR/name) of the PNGs (in the order documented at each function) and of
/// the gnuplot scripts that made them.
struct PlotFiles {
  std::vector<std::string> pngs;
  std::vector<std::string> scripts;
};

/// Writes DIR/STEM-errors.png (Fig. 12: e_p and e_o against time, state changes marked),
/// DIR/STEM-joints.png (Fig. 13: u and u_opt, or the sent qdot, of the 7 joints) and
/// DIR/STEM-estimates.png (estimate minus truth per axis [mm] and the normal error [deg] against
/// time), with their .dat/.gp files. Creates DIR. Empty data gives a figure saying so. Throws
/// PlotError.
PlotFiles write_trial_plots(const std::string& dir, const std::string& stem, const TrialTrace& trace,
                            const PlotOptions& options = {});

/// Writes DIR/failures.png (one bar per kind of failure reason (reason_kind) with its count, titled
/// with successes/trials; a run without failures says so) and DIR/estimates.png (Fig. 14: each
/// command's position [mm] and normal [deg] error per trial, failures highlighted), with their
/// .dat/.gp files. Creates DIR. Throws PlotError.
PlotFiles write_run_plots(const std::string& dir, const std::map<std::string, long>& failures_by_reason,
                          long trials, long successes, const std::vector<RunEstimate>& estimates,
                          const PlotOptions& options = {});

/// Writes DIR/by_condition.png: one panel per condition of `bins` (bin_conditions), the success
/// rate of each bin as a bar labelled with its trial count, titled with successes/trials; with
/// its .dat/.gp. Creates DIR. Throws PlotError.
PlotFiles write_condition_plots(const std::string& dir, const std::vector<ConditionBin>& bins, long trials,
                                long successes, const PlotOptions& options = {});

/// `reason` with each number that is a token of its own as '#' ("turned # deg, asked # deg"):
/// failures.png gives the reasons that differ only in their numbers one bar.
std::string reason_kind(const std::string& reason);

/// `reason` cut to at most `max_chars` at a word boundary, with "..." when cut (bar labels).
std::string shorten_label(const std::string& reason, std::size_t max_chars);

}  // namespace valved
