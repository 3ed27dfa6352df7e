// Operator command decoding and validation: a command line in valvectl's syntax (the first line
// of the input; the second, when there is one, is the daemon's state) parsed into a Command, sent
// through its DDS sample and back, and validated as the daemon's DDS thread validates it. A
// decoded command must survive the round trip unchanged and print; a rejection must say why.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "daemon/config/config.hpp"
#include "daemon/dds/command_text.hpp"
#include "daemon/dds/dds_command_rules.hpp"
#include "daemon/dds/dds_messages.hpp"
#include "daemon/dds/dds_status_format.hpp"
#include "fuzz_input.hpp"

namespace {

bool same(const valved::Command& a, const valved::Command& b) {
  if (a.kind != b.kind || a.target_count != b.target_count || a.id != b.id) return false;
  if (!(a.valve == b.valve.view())) return false;
  for (std::size_t i = 0; i < a.target_count; ++i) {
    const valved::ValveTarget &x = a.targets[i], &y = b.targets[i];
    if (!(x.valve == y.valve.view()) || x.direction != y.direction) return false;
    if (!(x.angle_rad == y.angle_rad)) return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const valved::CommandRules rules = [] {
    valved::CommandRules r;
    r.valves = {"left/a", "left/b", "right/a", "right/b", "P1/V2"};
    return r;
  }();
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::size_t nl = text.find('\n');
  std::istringstream line(text.substr(0, nl));
  std::vector<std::string> words;
  for (std::string w; line >> w;) words.push_back(w);

  valved::ProcedureConfig procedure;
  valved::Command command;
  command.id = 42;
  std::string why;
  if (!valved::parse_operator_command(words, procedure, command, why)) {
    FUZZ_CHECK(!why.empty());
    return 0;
  }
  FUZZ_CHECK(command.target_count <= valved::kMaxValveTargets);
  for (std::size_t i = 0; i < command.target_count; ++i)
    FUZZ_CHECK(std::isfinite(command.targets[i].angle_rad));

  valved::DdsCommandSample sample;
  valved::to_dds(command, "robot", sample);
  valved::Command back;
  FUZZ_CHECK(valved::from_dds(sample.msg, back));
  FUZZ_CHECK(same(command, back));
  FUZZ_CHECK(!valved::command_to_text(back).empty());

  valved::StatusSnapshot latest;
  const bool have_state = nl != std::string::npos;
  if (have_state) {
    latest.state.assign(text.substr(nl + 1));
    latest.simulator = !latest.state.empty() && (latest.state.chars[0] & 1) != 0;
  }
  const auto reason = valved::validate_command(back, rules, have_state ? &latest : nullptr);
  if (reason) FUZZ_CHECK(!reason->empty());
  return 0;
}
