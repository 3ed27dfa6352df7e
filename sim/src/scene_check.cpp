#include "sim/scene_check.hpp"

#include <cmath>
#include <cstdio>

#include "arm_posture.hpp"
#include "kinematics/arm.hpp"
#include "kinematics/arm_data.hpp"
#include "kinematics/control_law.hpp"

namespace sim {

namespace {

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", v);
  return b;
}

std::string valve_key(int p, int v) {
  return "panels[" + std::to_string(p) + "].valves[" + std::to_string(v) + "]";
}

bool finite(const Eigen::Isometry3d& T) {
  return T.matrix().allFinite();
}

bool finite(const Valve& v) {
  bool ok = v.at_panel.allFinite() && v.tilt.allFinite() && std::isfinite(v.standoff) &&
            std::isfinite(v.spoke_angle0) && std::isfinite(v.rim_radius) && std::isfinite(v.rim_thickness) &&
            std::isfinite(v.hub_radius) && std::isfinite(v.hub_front) && std::isfinite(v.spoke_width);
  for (const auto& l : v.leds) ok = ok && l.allFinite();
  return ok;
}

}  // namespace

bool ik_reaches(const kinematics::RobotDescription& robot, kinematics::Side side, const Valve& valve,
                const Eigen::Isometry3d& T_base_valve) {
  const kinematics::Arm arm(robot.arm(side));
  kinematics::ArmData data;
  kinematics::ControllerParams params;
  // Faster gains than the paper's: this is a solver, not a motion.
  params.kp = 10.0;
  params.ko = 10.0;
  params.joint_speed_limit = 4.0;
  params.damping_max = 0.05;
  const double period = params.period_s;
  for (int k = 0; k < 4; ++k) {
    // Fingers midway between two spokes (where eq. (3)'s roll phi puts them), 20 mm in.
    const double roll = valve.spoke_angle0 + M_PI / valve.spoke_count + 2.0 * M_PI * k / 4.0;
    const Eigen::Isometry3d target = detail::gripper_on_axis(T_base_valve, -0.02, roll);
    kinematics::JointVector q = detail::posture_for(robot.neutral, side);
    for (int it = 0; it < 600; ++it) {
      const kinematics::ControlStep step = kinematics::control_step(arm, data, params, q, target);
      if (step.position_error_m < 0.002 && step.orientation_error_rad < 0.01) return true;
      q += step.qdot * period;
    }
  }
  return false;
}

double reach_margin(const kinematics::ArmDescription& arm, const Eigen::Isometry3d& T_base_valve) {
  const auto& j = arm.joints;
  const Eigen::Isometry3d mount = Eigen::Translation3d(arm.mount.xyz) *
                                  Eigen::AngleAxisd(arm.mount.rpy.z(), Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(arm.mount.rpy.y(), Eigen::Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(arm.mount.rpy.x(), Eigen::Vector3d::UnitX());
  // The shoulder: on s0's axis at s1's height; s1's horizontal offset adds to the reach.
  const Eigen::Vector3d shoulder = mount * (j[0].origin.xyz + Eigen::Vector3d(0.0, 0.0, j[1].origin.xyz.z()));
  double reach = std::hypot(j[1].origin.xyz.x(), j[1].origin.xyz.y());
  for (int i = 2; i <= 5; ++i) reach += j[i].origin.xyz.norm();
  const double wrist_to_tip =
      j[6].origin.xyz.norm() + arm.wrist_to_hand.xyz.norm() + arm.hand_to_gripper.xyz.norm();
  const Eigen::Vector3d c = T_base_valve.translation();
  const Eigen::Vector3d n = T_base_valve.linear().col(2);
  // Fingertips 20 mm past the wheel's mid-plane, the gripper along the wheel axis.
  const Eigen::Vector3d wrist = c + n * (wrist_to_tip - 0.02);
  if (n.dot(shoulder - c) <= 0.0) return -(shoulder - c).norm();
  // A straight arm is singular; keep 3 % of the reach in hand.
  return 0.97 * reach - (wrist - shoulder).norm();
}

std::vector<SceneIssue> check_scene(const Scene& s, const kinematics::RobotDescription& robot) {
  std::vector<SceneIssue> out;
  const Randomization& r = s.randomize;
  const double fw = robot.finger_width, ft = robot.finger_thickness;
  if (s.panels.empty()) out.push_back({"panels", "a scene needs at least one panel"});

  struct Placed {
    int p, v;
    Eigen::Vector3d c;
    double radius;
  };
  std::vector<Placed> placed;
  for (std::size_t p = 0; p < s.panels.size(); ++p) {
    const Panel& panel = s.panels[p];
    const std::string pk = "panels[" + std::to_string(p) + "]";
    if (!finite(panel.T_base_panel) || !std::isfinite(panel.width) || !std::isfinite(panel.height)) {
      out.push_back({pk, "non-finite pose or size"});
      continue;
    }
    for (std::size_t v = 0; v < panel.valves.size(); ++v) {
      const Valve& valve = panel.valves[v];
      const std::string vk = valve_key(static_cast<int>(p), static_cast<int>(v));
      const std::string name = panel.name + "/" + valve.name;
      if (!finite(valve)) {
        out.push_back({vk, "non-finite value"});
        continue;
      }
      const double outer = valve.rim_radius + 0.5 * valve.rim_thickness;
      const double inner = valve.rim_radius - 0.5 * valve.rim_thickness;
      // On its panel, with the position jitter.
      const double jx = std::abs(valve.at_panel.x()) + outer + r.valve_position;
      const double jy = std::abs(valve.at_panel.y()) + outer + r.valve_position;
      if (jx > 0.5 * panel.width || jy > 0.5 * panel.height) {
        out.push_back({vk + ".at", name + ": wheel reaches past the panel's edge (needs " + fmt(jx) + " x " +
                                       fmt(jy) + " m of half-size, panel has " + fmt(0.5 * panel.width) +
                                       " x " + fmt(0.5 * panel.height) + ")"});
      }
      // Clear of the panel face when tilted (worst tilt of the randomization).
      const double tx = std::abs(valve.tilt.x()) + r.valve_tilt, ty = std::abs(valve.tilt.y()) + r.valve_tilt;
      const double cos_t = std::cos(std::min(tx, M_PI / 2)) * std::cos(std::min(ty, M_PI / 2));
      const double low = valve.standoff - outer * std::sqrt(std::max(0.0, 1.0 - cos_t * cos_t));
      if (low <= 0.0) {
        out.push_back({vk + ".standoff", name + ": tilted wheel cuts into the panel (rim " + fmt(-low) +
                                             " m behind the face at the worst tilt); increase standoff"});
      }
      if (valve.hub_radius >= inner) {
        out.push_back({vk + ".hub_radius", name + ": hub (" + fmt(valve.hub_radius) +
                                               " m) fills the rim (inner " + fmt(inner) + " m)"});
      } else if (fw <= valve.hub_radius || fw + ft >= inner) {
        out.push_back({vk + ".hub_radius", name + ": the gripper's fingers (" + fmt(fw) + ".." +
                                               fmt(fw + ft) + " m from its axis) do not fit between hub (" +
                                               fmt(valve.hub_radius) + ") and rim (" + fmt(inner) + ")"});
      }
      // LEDs on the wheel: between hub and rim's outer edge, near the wheel's plane.
      const auto nominal = nominal_leds(valve, s.leds);
      bool offsets = false;
      for (int i = 0; i < 4; ++i) offsets = offsets || (valve.leds[i] - nominal[i]).norm() > 1e-12;
      for (int i = 0; i < 4; ++i) {
        const Eigen::Vector3d& l = valve.leds[i];
        const double rho = std::hypot(l.x(), l.y());
        if (rho < valve.hub_radius || rho > outer + 0.005 || std::abs(l.z()) > 0.03) {
          out.push_back({offsets ? vk + ".led_offsets" : std::string("leds.radius_on_wheel"),
                         name + ": LED " + std::to_string(i) + " is off its wheel (" + fmt(rho) +
                             " m from the centre, " + fmt(l.z()) + " m off the plane; the wheel spans " +
                             fmt(valve.hub_radius) + ".." + fmt(outer) + " m)"});
          break;
        }
      }
      const Eigen::Isometry3d T_base_valve = panel.T_base_panel * panel_to_valve(valve);
      // Reach: with the worst position jitter taken off the margin.
      const double jitter = std::sqrt(3.0) * r.panel_position + std::sqrt(2.0) * r.valve_position +
                            r.panel_yaw * valve.at_panel.norm();
      const double ml = reach_margin(robot.arm(kinematics::Side::kLeft), T_base_valve) - jitter;
      const double mr = reach_margin(robot.arm(kinematics::Side::kRight), T_base_valve) - jitter;
      if (ml < 0.0 && mr < 0.0) {
        out.push_back({vk + ".at", name + ": out of reach of both arms (short by " + fmt(-ml) + " m left, " +
                                       fmt(-mr) + " m right, allowing for the randomization)"});
      } else if (!(ml >= 0.0 && ik_reaches(robot, kinematics::Side::kLeft, valve, T_base_valve)) &&
                 !(mr >= 0.0 && ik_reaches(robot, kinematics::Side::kRight, valve, T_base_valve))) {
        out.push_back(
            {vk + ".at", name + ": out of reach of both arms (no joint solution within the limits puts "
                                "the gripper into the wheel along its axis)"});
      }
      placed.push_back({static_cast<int>(p), static_cast<int>(v), T_base_valve.translation(),
                        outer + r.valve_position * std::sqrt(2.0)});
    }
  }
  for (std::size_t i = 0; i < placed.size(); ++i) {
    for (std::size_t k = 0; k < i; ++k) {
      const Placed& a = placed[i];
      const Placed& b = placed[k];
      const double extra = a.p == b.p ? 0.0 : 2.0 * std::sqrt(3.0) * r.panel_position;
      const double need = a.radius + b.radius + extra;
      const double d = (a.c - b.c).norm();
      if (d < need) {
        out.push_back({valve_key(a.p, a.v) + ".at",
                       s.panels[a.p].name + "/" + s.panels[a.p].valves[a.v].name + " overlaps " +
                           s.panels[b.p].name + "/" + s.panels[b.p].valves[b.v].name + " (centres " + fmt(d) +
                           " m apart, wheels need " + fmt(need) + " m)"});
      }
    }
  }
  const int nv = valve_count(s);
  for (std::size_t i = 0; i < s.schedule.size(); ++i) {
    const OperatorCommand& c = s.schedule[i];
    const std::string k = "schedule[" + std::to_string(i) + "]";
    if (c.valve < 0 || c.valve >= nv) out.push_back({k + ".valve", "no such valve"});
    if (!(std::isfinite(c.angle) && c.angle > 0.0)) out.push_back({k + ".angle_deg", "must be > 0"});
    if (!std::isfinite(c.at_s) || c.at_s < 0.0) out.push_back({k + ".at_s", "must be >= 0"});
  }
  for (std::size_t i = 0; i < s.reflections.size(); ++i) {
    if (s.reflections[i].panel < 0 || s.reflections[i].panel >= static_cast<int>(s.panels.size())) {
      out.push_back({"reflections[" + std::to_string(i) + "].panel", "no such panel"});
    }
  }
  return out;
}

}  // namespace sim
