// valve-kin: checks a robot model from the command line.
//   valve-kin fk    --arm left|right --q q1,...,q7 [--frame hand|gripper|camera|wrist] [--config FILE]
//   valve-kin reach --arm left|right --target x,y,z,qw,qx,qy,qz [--from q1,...,q7] [--frame ...]
//                   [--config FILE] [--max-time S]
// fk prints the tool pose in the base frame; reach runs the controller of sec. 5.2 in closed loop
// at the configured period and gains (q integrates qdot exactly) and prints where it ended.
// JSON on stdout; bad arguments: a message on stderr and exit status 2.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "daemon/config/config.hpp"
#include "daemon/config/config_error.hpp"
#include "daemon/config/robot_loader.hpp"
#include "kinematics/control_law.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "kinematics/quaternion_error.hpp"

namespace {

constexpr const char* kUsage =
    "usage: valve-kin fk --arm left|right --q q1,...,q7 [--frame hand|gripper|camera|wrist] [--config FILE]\n"
    "       valve-kin reach --arm left|right --target x,y,z,qw,qx,qy,qz [--from q1,...,q7]\n"
    "                       [--frame hand|gripper|camera|wrist] [--config FILE] [--max-time S]\n";

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::vector<double> parse_list(const std::string& flag, const std::string& text, std::size_t count) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || end == item.c_str() || *end != '\0' || !std::isfinite(v)) {
      throw UsageError(flag + ": '" + item + "' is not a finite number");
    }
    out.push_back(v);
  }
  if (out.size() != count) {
    throw UsageError(flag + ": expected " + std::to_string(count) + " comma-separated numbers, got " +
                     std::to_string(out.size()));
  }
  return out;
}

kinematics::JointVector joints(const std::vector<double>& v) {
  kinematics::JointVector q;
  for (int i = 0; i < kinematics::kArmJoints; ++i) q[i] = v[static_cast<std::size_t>(i)];
  return q;
}

std::string json_list(const double* v, int n) {
  std::string s = "[";
  char buf[64];
  for (int i = 0; i < n; ++i) {
    std::snprintf(buf, sizeof buf, "%s%.9g", i ? ", " : "", v[i]);
    s += buf;
  }
  return s + "]";
}

std::string pose_json(const kinematics::Pose& t) {
  const Eigen::Quaterniond q(t.linear());
  const double quat[4] = {q.w(), q.x(), q.y(), q.z()};
  return "\"position\": " + json_list(t.translation().data(), 3) + ", \"quaternion\": " + json_list(quat, 4);
}

int run(int argc, char** argv) {
  if (argc < 2) throw UsageError("missing command (fk or reach)");
  const std::string command = argv[1];
  if (command == "-h" || command == "--help") {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (command != "fk" && command != "reach") throw UsageError("unknown command '" + command + "'");
  const std::map<std::string, bool> known = {{"--arm", true},
                                             {"--q", command == "fk"},
                                             {"--frame", true},
                                             {"--config", true},
                                             {"--target", command == "reach"},
                                             {"--from", command == "reach"},
                                             {"--max-time", command == "reach"}};
  std::map<std::string, std::string> opt;
  for (int i = 2; i < argc; ++i) {
    const std::string flag = argv[i];
    const auto it = known.find(flag);
    if (it == known.end() || !it->second) throw UsageError("unknown option '" + flag + "' for " + command);
    if (i + 1 >= argc) throw UsageError(flag + ": missing value");
    if (opt.count(flag)) throw UsageError(flag + ": given twice");
    opt[flag] = argv[++i];
  }
  if (!opt.count("--arm")) throw UsageError("--arm is required (left or right)");
  const std::string arm_name = opt["--arm"];
  if (arm_name != "left" && arm_name != "right")
    throw UsageError("--arm: expected left or right, got '" + arm_name + "'");
  const kinematics::Side side = arm_name == "left" ? kinematics::Side::kLeft : kinematics::Side::kRight;
  const std::string frame_name = opt.count("--frame") ? opt["--frame"] : "gripper";
  const std::map<std::string, kinematics::ToolFrame> frames = {{"hand", kinematics::ToolFrame::kHand},
                                                               {"gripper", kinematics::ToolFrame::kGripper},
                                                               {"camera", kinematics::ToolFrame::kCamera},
                                                               {"wrist", kinematics::ToolFrame::kWrist}};
  if (!frames.count(frame_name)) {
    throw UsageError("--frame: expected hand, gripper, camera or wrist, got '" + frame_name + "'");
  }
  const kinematics::ToolFrame frame = frames.at(frame_name);
  std::vector<double> q_list, target_list;
  if (command == "fk") {
    if (!opt.count("--q")) throw UsageError("--q is required");
    q_list = parse_list("--q", opt["--q"], 7);
  } else {
    if (!opt.count("--target")) throw UsageError("--target is required");
    target_list = parse_list("--target", opt["--target"], 7);
    if (opt.count("--from")) q_list = parse_list("--from", opt["--from"], 7);
  }
  double max_time = 60.0;
  if (opt.count("--max-time")) {
    max_time = parse_list("--max-time", opt["--max-time"], 1)[0];
    if (!(max_time > 0.0) || max_time > 3600.0) throw UsageError("--max-time: expected (0, 3600] s");
  }

  const valved::Config config =
      valved::load_config(opt.count("--config") ? opt["--config"] : "etc/valved.yaml");
  const kinematics::RobotDescription robot = valved::load_robot(config);
  const kinematics::Arm arm(robot.arm(side));
  kinematics::ArmData data;

  if (command == "fk") {
    const kinematics::JointVector q = joints(q_list);
    const kinematics::Pose& t = kinematics::forward(arm, data, q, frame);
    std::printf("{\"arm\": \"%s\", \"frame\": \"%s\", %s, \"within_limits\": %s}\n", arm_name.c_str(),
                frame_name.c_str(), pose_json(t).c_str(), arm.within_limits(q) ? "true" : "false");
    return 0;
  }

  kinematics::JointVector q =
      q_list.empty() ? joints({robot.neutral.begin(), robot.neutral.end()}) : joints(q_list);
  if (!arm.within_limits(q)) throw UsageError("--from: joints outside the arm's position limits");
  Eigen::Quaterniond qd(target_list[3], target_list[4], target_list[5], target_list[6]);
  if (!(qd.norm() > 1e-9)) throw UsageError("--target: the quaternion w,x,y,z must not be zero");
  qd.normalize();
  kinematics::Pose target = kinematics::Pose::Identity();
  target.translation() = Eigen::Vector3d(target_list[0], target_list[1], target_list[2]);
  target.linear() = qd.toRotationMatrix();

  const kinematics::ControllerParams params = config.control;
  const int max_steps = static_cast<int>(std::ceil(max_time / params.period_s));
  kinematics::ControlStep s;
  int steps = 0, still = 0;
  const int still_steps = static_cast<int>(std::ceil(1.0 / params.period_s));
  for (; steps < max_steps; ++steps) {
    s = kinematics::control_step(arm, data, params, q, target, frame);
    if (s.converged) break;
    // At rest for a second without converging: the closest reachable pose.
    still = s.qdot.cwiseAbs().maxCoeff() < 1e-4 ? still + 1 : 0;
    if (still >= still_steps) break;
    q += s.qdot * params.period_s;
  }
  const kinematics::Pose& t = kinematics::forward(arm, data, q, frame);
  std::printf(
      "{\"arm\": \"%s\", \"frame\": \"%s\", \"converged\": %s, \"joints\": %s, \"position_error_m\": %.9g, "
      "\"orientation_error_rad\": %.9g, \"time_s\": %.6g, \"steps\": %d, \"held_joints\": %d, \"final\": "
      "{%s}}\n",
      arm_name.c_str(), frame_name.c_str(), s.converged ? "true" : "false", json_list(q.data(), 7).c_str(),
      s.position_error_m, s.orientation_error_rad, steps * params.period_s, steps,
      static_cast<int>(s.held_joints), pose_json(t).c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "valve-kin: %s\n%s", e.what(), kUsage);
    return 2;
  } catch (const valved::ConfigError& e) {
    std::fprintf(stderr, "valve-kin: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "valve-kin: %s\n", e.what());
    return 1;
  }
}
