#pragma once
/// fsm::ValveLayout: how many valves each panel has, which is what makes an operator's
/// PANEL/VALVE numbers a valve the robot may be sent to (a scene gives its own, a real robot's
/// config its panels of equal size). Fixed size, so the machine checks a job against it in the
/// control thread without allocating.

#include <array>
#include <cstdint>

#include "fsm/job.hpp"

namespace fsm {

/// Whether a valve is one of the layout's, and if not, why.
enum class ValveCheck : std::uint8_t { kKnown, kUnknownPanel, kUnknownValve };

/// "known", "unknown panel", "unknown valve".
const char* to_string(ValveCheck c) noexcept;

class ValveLayout {
 public:
  /// ValveId numbers panels and valves in one byte each, from 1.
  static constexpr int kMaxPanels = 255;
  static constexpr int kMaxValves = 255;

  /// No panels: every valve is unknown.
  ValveLayout() = default;
  /// `panels` panels of `valves_per_panel` valves each (as far as they fit).
  static ValveLayout uniform(int panels, int valves_per_panel) noexcept {
    ValveLayout l;
    for (int p = 0; p < panels && l.add_panel(valves_per_panel); ++p) {
    }
    return l;
  }

  /// Adds the next panel with `valves` valves (none: a panel numbered, but no valve on it known);
  /// false, and nothing added, when the layout is full or `valves` is not in 0..kMaxValves.
  bool add_panel(int valves) noexcept {
    if (panels_ == kMaxPanels || valves < 0 || valves > kMaxValves) return false;
    valves_[static_cast<std::size_t>(panels_++)] = static_cast<std::uint8_t>(valves);
    return true;
  }

  int panels() const noexcept { return panels_; }
  /// The valve count of panel `panel` (1-based); 0 when there is no such panel.
  int valves(int panel) const noexcept {
    return panel >= 1 && panel <= panels_ ? valves_[static_cast<std::size_t>(panel - 1)] : 0;
  }

  ValveCheck check(ValveId id) const noexcept {
    if (id.panel < 1 || id.panel > panels_) return ValveCheck::kUnknownPanel;
    if (id.valve < 1 || id.valve > valves(id.panel)) return ValveCheck::kUnknownValve;
    return ValveCheck::kKnown;
  }

 private:
  std::array<std::uint8_t, kMaxPanels> valves_{};
  int panels_ = 0;
};

}  // namespace fsm
