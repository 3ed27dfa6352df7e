#include "daemon/drivers/daemon_valve_names.hpp"

#include <string>

namespace valved {

ValveNames::ValveNames(const ProcedureConfig& procedure) {
  valves_per_panel_.assign(static_cast<std::size_t>(procedure.panels), procedure.valves_per_panel);
  for (std::size_t p = 0; p < valves_per_panel_.size(); ++p) {
    for (int v = 0; v < valves_per_panel_[p]; ++v) add(p, v, nullptr);
  }
}

ValveNames::ValveNames(const std::vector<std::vector<std::string>>& panels) {
  for (const auto& valves : panels) valves_per_panel_.push_back(static_cast<int>(valves.size()));
  for (std::size_t p = 0; p < panels.size(); ++p) {
    for (int v = 0; v < valves_per_panel_[p]; ++v) add(p, v, &panels[p][static_cast<std::size_t>(v)]);
  }
}

void ValveNames::add(std::size_t p, int v, const std::string* named) {
  const fsm::ValveId id{static_cast<std::uint8_t>(p + 1), static_cast<std::uint8_t>(v + 1)};
  const std::string numbers = std::to_string(p + 1) + "/" + std::to_string(v + 1);
  if (named != nullptr) {
    entries_.push_back({*named, id});
    preferred_.push_back(*named);
  } else {
    preferred_.push_back(numbers);
  }
  entries_.push_back({numbers, id});
  entries_.push_back({"P" + std::to_string(p + 1) + "/V" + std::to_string(v + 1), id});
}

std::optional<fsm::ValveId> ValveNames::find(std::string_view name) const noexcept {
  for (const Entry& e : entries_) {
    if (e.name == name) return e.id;
  }
  return std::nullopt;
}

int ValveNames::flat_index(fsm::ValveId id) const noexcept {
  if (id.panel < 1 || id.panel > valves_per_panel_.size()) return -1;
  if (id.valve < 1 || id.valve > valves_per_panel_[id.panel - 1]) return -1;
  int flat = 0;
  for (int p = 0; p + 1 < id.panel; ++p) flat += valves_per_panel_[static_cast<std::size_t>(p)];
  return flat + id.valve - 1;
}

std::string_view ValveNames::name(fsm::ValveId id) const noexcept {
  const int flat = flat_index(id);
  if (flat < 0) return "?";
  return preferred_[static_cast<std::size_t>(flat)];
}

fsm::ValveLayout ValveNames::layout() const noexcept {
  fsm::ValveLayout l;
  for (const int valves : valves_per_panel_) (void)l.add_panel(valves);
  return l;
}

std::vector<std::string> ValveNames::all() const {
  std::vector<std::string> names;
  for (const Entry& e : entries_) names.push_back(e.name);
  return names;
}

}  // namespace valved
