#pragma once
/// valved::ValveNames: the operator's names of the valves and the control core's fsm::ValveId
/// (1-based panel and valve numbers). With a scene, "panel/valve" as the scene names it (e.g.
/// "left/b" = 1/2; the simulator's backend gives them, valved::valve_names); always the numbers
/// "P/V" and "PP/VV" for P in 1..procedure.panels, V in 1..procedure.valves_per_panel (the scene's
/// counts when there is one). Built at set-up; lookups allocate nothing.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "daemon/config/config.hpp"
#include "fsm/job.hpp"
#include "fsm/valve_layout.hpp"

namespace valved {

class ValveNames {
 public:
  /// A real robot's: the numbers of procedure.panels panels of procedure.valves_per_panel valves.
  explicit ValveNames(const ProcedureConfig& procedure);
  /// A scene's: each panel's valves by their qualified names ("left/b"), panels in order.
  explicit ValveNames(const std::vector<std::vector<std::string>>& panels);

  /// The valve of a name, or nothing. RT-safe (no allocation).
  std::optional<fsm::ValveId> find(std::string_view name) const noexcept;
  /// The preferred name of a valve ("left/b", or "1/2" without a scene). RT-safe.
  std::string_view name(fsm::ValveId id) const noexcept;
  /// Flat index (panels in order, valves in order), -1 when unknown. RT-safe.
  int flat_index(fsm::ValveId id) const noexcept;
  /// Every accepted name (for the DDS command rules).
  std::vector<std::string> all() const;
  /// The panels' valve counts, as the machine checks a job's valve against them.
  fsm::ValveLayout layout() const noexcept;

 private:
  void add(std::size_t panel, int valve, const std::string* named);

  struct Entry {
    std::string name;
    fsm::ValveId id;
  };
  std::vector<Entry> entries_;
  std::vector<int> valves_per_panel_;
  std::vector<std::string> preferred_;  // by flat index
};

}  // namespace valved
