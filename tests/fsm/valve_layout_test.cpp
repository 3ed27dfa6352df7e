// fsm::ValveLayout: each panel's own valve count bounds the valves a job may name, and the
// machine rejects a job outside it with the reason.
#include "fsm/valve_layout.hpp"

#include <gtest/gtest.h>

#include "machine_driver.hpp"

namespace {

using fsm::ValveCheck;
using fsm::ValveLayout;

fsm::ValveId id(int panel, int valve) {
  return {static_cast<std::uint8_t>(panel), static_cast<std::uint8_t>(valve)};
}

/// Three panels of 1, 3 and 4 valves.
ValveLayout one_three_four() {
  ValveLayout l;
  EXPECT_TRUE(l.add_panel(1));
  EXPECT_TRUE(l.add_panel(3));
  EXPECT_TRUE(l.add_panel(4));
  return l;
}

TEST(ValveLayout, EachPanelHasItsOwnValveCount) {
  const ValveLayout l = one_three_four();
  EXPECT_EQ(l.panels(), 3);
  EXPECT_EQ(l.valves(1), 1);
  EXPECT_EQ(l.valves(2), 3);
  EXPECT_EQ(l.valves(3), 4);
  EXPECT_EQ(l.valves(0), 0);
  EXPECT_EQ(l.valves(4), 0);
  EXPECT_EQ(l.check(id(1, 1)), ValveCheck::kKnown);
  EXPECT_EQ(l.check(id(1, 2)), ValveCheck::kUnknownValve);
  EXPECT_EQ(l.check(id(2, 3)), ValveCheck::kKnown);
  EXPECT_EQ(l.check(id(2, 4)), ValveCheck::kUnknownValve);  // a valve 4 on the panel of 3
  EXPECT_EQ(l.check(id(3, 4)), ValveCheck::kKnown);
  EXPECT_EQ(l.check(id(3, 5)), ValveCheck::kUnknownValve);
  EXPECT_EQ(l.check(id(3, 0)), ValveCheck::kUnknownValve);
  EXPECT_EQ(l.check(id(4, 1)), ValveCheck::kUnknownPanel);
  EXPECT_EQ(l.check(id(0, 1)), ValveCheck::kUnknownPanel);
  EXPECT_STREQ(fsm::to_string(ValveCheck::kUnknownPanel), "unknown panel");
  EXPECT_STREQ(fsm::to_string(ValveCheck::kUnknownValve), "unknown valve");
}

TEST(ValveLayout, UniformPanelsAndItsLimits) {
  const ValveLayout l = ValveLayout::uniform(2, 4);
  EXPECT_EQ(l.panels(), 2);
  EXPECT_EQ(l.check(id(2, 4)), ValveCheck::kKnown);
  EXPECT_EQ(l.check(id(3, 1)), ValveCheck::kUnknownPanel);
  EXPECT_EQ(ValveLayout().check(id(1, 1)), ValveCheck::kUnknownPanel);  // no panels: nothing known
  ValveLayout full = ValveLayout::uniform(ValveLayout::kMaxPanels, 1);
  EXPECT_EQ(full.panels(), ValveLayout::kMaxPanels);
  EXPECT_FALSE(full.add_panel(1));
  ValveLayout l2;
  EXPECT_FALSE(l2.add_panel(-1));
  EXPECT_FALSE(l2.add_panel(ValveLayout::kMaxValves + 1));
  EXPECT_EQ(l2.panels(), 0);
  // A panel without valves keeps the numbers of those after it.
  EXPECT_TRUE(l2.add_panel(0));
  EXPECT_TRUE(l2.add_panel(2));
  EXPECT_EQ(l2.check(id(1, 1)), ValveCheck::kUnknownValve);
  EXPECT_EQ(l2.check(id(2, 2)), ValveCheck::kKnown);
}

TEST(ValveLayout, TheMachineTakesJobsOnEveryPanelOfItsLayoutOnly) {
  fsm::MachineParams p = machine_test::Driver::params();
  p.valves = one_three_four();
  machine_test::Driver d(p);
  d.target(2, 4);
  d.tick();
  EXPECT_FALSE(d.last_ack.accepted);
  EXPECT_STREQ(d.last_ack.why, "unknown valve");
  d.target(4, 1);
  d.tick();
  EXPECT_FALSE(d.last_ack.accepted);
  EXPECT_STREQ(d.last_ack.why, "unknown panel");
  EXPECT_EQ(d.m.state(), fsm::State::kIdle);
  d.target(3, 4);  // beyond the config's two panels: the third panel's last valve
  d.tick();
  EXPECT_TRUE(d.last_ack.accepted) << d.last_ack.why;
  EXPECT_EQ(d.m.state(), fsm::State::kHeadSearch);
  EXPECT_EQ(d.m.job().valve, id(3, 4));
}

}  // namespace
