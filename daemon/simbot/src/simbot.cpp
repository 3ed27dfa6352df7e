#include "daemon/simbot/simbot.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <sstream>

#include "baxter_core_msgs.h"
#include "daemon/dds/dds_messages.hpp"
#include "daemon/dds/dds_participant.hpp"
#include "daemon/dds/dds_topic.hpp"
#include "ros2.h"
#include "rt/rt_setup.hpp"
#include "sim/scene.hpp"
#include "sim/valve_physics.hpp"

namespace valved {

namespace {

constexpr std::int32_t kVelocityMode = 2;
// The head's pan servo: the error over this time constant, capped at speed_ratio * its limit.
constexpr double kHeadTauS = 0.05;
constexpr std::size_t kJointCount = 17;  // 15 of ours, two gripper fingers a bridge also sends

/// Index 0-6 of a limb's joint from its name ("left_e1" -> 3 for side 0); -1 if not that limb's.
int joint_index(const char* name, int side) noexcept {
  static constexpr const char* kSuffix[] = {"s0", "s1", "e0", "e1", "w0", "w1", "w2"};
  const char* prefix = side == 0 ? "left_" : "right_";
  const std::size_t n = std::strlen(prefix);
  if (name == nullptr || std::strncmp(name, prefix, n) != 0) return -1;
  for (int j = 0; j < 7; ++j) {
    if (std::strcmp(name + n, kSuffix[j]) == 0) return j;
  }
  return -1;
}

/// "left/b" for the world's flat valve index.
std::string flat_valve_name(const sim::Scene& scene, int flat) {
  for (int p = 0; p < static_cast<int>(scene.panels.size()); ++p) {
    const int n = static_cast<int>(scene.panels[static_cast<std::size_t>(p)].valves.size());
    if (flat < n) return sim::qualified_name(scene, p, flat);
    flat -= n;
  }
  return "-";
}

}  // namespace

struct SimBot::Dds {
  explicit Dds(const Config& c)
      : participant(c.dds),
        js_topic(participant, sensor_msgs_msg_dds__JointState__desc, c.backend.topics.joint_states.c_str(),
                 DdsTopicKind::kRos),
        state_topic(participant, baxter_core_msgs_msg_dds__AssemblyState__desc,
                    c.backend.topics.robot_state.c_str(), DdsTopicKind::kRos),
        head_state_topic(participant, baxter_core_msgs_msg_dds__HeadState__desc,
                         c.backend.topics.head_state.c_str(), DdsTopicKind::kRos),
        left_topic(participant, baxter_core_msgs_msg_dds__JointCommand__desc,
                   c.backend.topics.left_command.c_str(), DdsTopicKind::kRos),
        right_topic(participant, baxter_core_msgs_msg_dds__JointCommand__desc,
                    c.backend.topics.right_command.c_str(), DdsTopicKind::kRos),
        head_topic(participant, baxter_core_msgs_msg_dds__HeadPanCommand__desc,
                   c.backend.topics.head_command.c_str(), DdsTopicKind::kRos),
        js(js_topic),
        state(state_topic),
        head_state(head_state_topic),
        left(left_topic),
        right(right_topic),
        head(head_topic) {
    // Baxter's order is not ours: head first, then the grippers, right arm, left arm.
    const auto ours = baxter_joint_names();  // left 0-6, right 7-13, head 14
    std::size_t k = 0;
    slot[k] = 14;
    names[k++] = ours[14];
    slot[k] = -1;
    names[k++] = "l_gripper_l_finger_joint";
    slot[k] = -1;
    names[k++] = "r_gripper_l_finger_joint";
    for (int i = 7; i < 14; ++i) {
      slot[k] = i;
      names[k++] = ours[static_cast<std::size_t>(i)];
    }
    for (int i = 0; i < 7; ++i) {
      slot[k] = i;
      names[k++] = ours[static_cast<std::size_t>(i)];
    }
    for (std::size_t i = 0; i < kJointCount; ++i) name_ptrs[i] = names[i].data();
    msg.header.frame_id = frame_id;
    msg.name = {kJointCount, kJointCount, name_ptrs.data(), false};
    msg.position = {kJointCount, kJointCount, position.data(), false};
    msg.velocity = {kJointCount, kJointCount, velocity.data(), false};
    msg.effort = {0, 0, nullptr, false};
  }

  DdsParticipant participant;
  DdsTopic js_topic, state_topic, head_state_topic, left_topic, right_topic, head_topic;
  DdsWriter<sensor_msgs_msg_dds__JointState_> js;
  DdsWriter<baxter_core_msgs_msg_dds__AssemblyState_> state;
  DdsWriter<baxter_core_msgs_msg_dds__HeadState_> head_state;
  DdsReader<baxter_core_msgs_msg_dds__JointCommand_> left, right;
  DdsReader<baxter_core_msgs_msg_dds__HeadPanCommand_> head;

  std::array<std::string, kJointCount> names;
  std::array<int, kJointCount> slot{};  // our index (0-14) or -1 for a gripper
  std::array<char*, kJointCount> name_ptrs{};
  std::array<double, kJointCount> position{};
  std::array<double, kJointCount> velocity{};
  char frame_id[1] = {'\0'};
  sensor_msgs_msg_dds__JointState_ msg{};
};

SimBot::SimBot(const Config& config, const kinematics::RobotDescription& robot, const sim::Scene& scene,
               std::uint64_t seed, SimBotOptions options)
    : clock_(1.0),
      scene_(scene),
      options_(options),
      sim_(std::make_unique<SimBackend>(config, robot, scene, seed, clock_)),
      dds_(std::make_unique<Dds>(config)),
      head_vmax_(robot.head.pan.velocity) {
  motion_t_.reserve(kMaxMotionTimes);
  sim_->with_world([&](const sim::World& w) {
    for (int v = 0; v < w.valve_count(); ++v) start_angle_rad_.push_back(w.valve(v).angle);
    return 0;
  });
}

SimBot::~SimBot() {
  stop();
}

void SimBot::start() {
  if (thread_.joinable()) return;
  stop_.store(false);
  std::atomic<bool> world_started{false};
  thread_ = std::thread([this, &world_started] {
    set_priority();
    // Started from here, the world's own thread inherits this one's scheduling: a starved world
    // would hold the newest command over commands it never applied.
    sim_->start();
    world_started.store(true);
    run();
  });
  while (!world_started.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

void SimBot::set_priority() noexcept {
  if (options_.rt_priority <= 0) return;
  rt::RtPolicy policy;
  policy.priority = options_.rt_priority;
  policy.lock_memory = false;
  try {
    (void)rt::RtSetup(policy).apply_to_current_thread();  // "try": refused is fine
  } catch (...) {
  }
}

void SimBot::stop() {
  stop_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
  sim_->stop();
}

bool SimBot::estopped(double now) const noexcept {
  if (manual_estop_.load(std::memory_order_relaxed)) return true;
  const double turn_t = turn_estop_t_.load(std::memory_order_relaxed);
  if (turn_t >= 0.0 && (options_.estop_for_s < 0.0 || now < turn_t + options_.estop_for_s)) return true;
  if (options_.estop_at_s < 0.0 || now < options_.estop_at_s) return false;
  return options_.estop_for_s < 0.0 || now < options_.estop_at_s + options_.estop_for_s;
}

void SimBot::watch_turn(double now) noexcept {
  if (options_.estop_when_turning_deg < 0.0 || turn_estop_t_.load(std::memory_order_relaxed) >= 0.0) return;
  const double limit = options_.estop_when_turning_deg * M_PI / 180.0;
  int turned = -1;
  double angle = 0.0;
  sim_->with_world([&](const sim::World& w) {
    for (int v = 0; v < w.valve_count() && turned < 0; ++v) {
      angle = w.valve(v).angle;
      if (std::abs(angle - start_angle_rad_[static_cast<std::size_t>(v)]) >= limit) turned = v;
    }
    return 0;
  });
  if (turned < 0) return;
  const std::string name = flat_valve_name(scene_, turned);
  {
    std::lock_guard lock(mutex_);
    turn_estop_valve_ = name;
    turn_estop_deg_ = angle * 180.0 / M_PI;
  }
  ever_estopped_.store(true);
  turn_estop_t_.store(now);
  std::printf("valve-simbot: e-stop pressed at %.2f s (%s turned to %.1f deg)\n", now, name.c_str(),
              angle * 180.0 / M_PI);
  std::fflush(stdout);
}

void SimBot::note_estop(double now) noexcept {
  const bool held = estopped(now);
  if (held == was_held_) return;
  was_held_ = held;
  std::lock_guard lock(mutex_);
  (held ? estop_t_ : release_t_) = now;
}

void SimBot::set_estop(bool pressed) noexcept {
  if (pressed) ever_estopped_.store(true);
  manual_estop_.store(pressed);
}

void SimBot::take_commands(double now) noexcept {
  std::lock_guard lock(mutex_);
  const bool held = estopped(now);
  for (int side = 0; side < 2; ++side) {
    auto& reader = side == 0 ? dds_->left : dds_->right;
    LimbRecord& rec = limbs_[static_cast<std::size_t>(side)];
    reader.take([&](const baxter_core_msgs_msg_dds__JointCommand_& c, const dds_sample_info_t& info) {
      if (!info.valid_data) return;
      if (c.mode != kVelocityMode) {
        ++rec.other_modes;
        return;
      }
      kinematics::JointVector v = rec.last;
      const std::uint32_t n = std::min(c.names._length, c.command._length);
      for (std::uint32_t i = 0; i < n; ++i) {
        const int j = joint_index(c.names._buffer[i], side);
        if (j < 0) {
          ++rec.unknown_names;
          return;
        }
        v[j] = c.command._buffer[i];
      }
      if (!v.allFinite()) {
        ++rec.unknown_names;
        return;
      }
      rec.last = v;
      rec.last_t = now;
      ++rec.commands;
      if (held && v.cwiseAbs().maxCoeff() > 0.0) ++rec.nonzero_while_held;
      if (v.cwiseAbs().maxCoeff() > 0.0 && motion_t_.size() < kMaxMotionTimes) motion_t_.push_back(now);
    });
  }
  dds_->head.take([&](const baxter_core_msgs_msg_dds__HeadPanCommand_& h, const dds_sample_info_t& info) {
    if (!info.valid_data || !std::isfinite(h.target) || !std::isfinite(h.speed_ratio)) return;
    head_target_ = h.target;
    head_speed_ratio_ = std::clamp(h.speed_ratio, 0.0, 1.0);
    has_head_target_ = true;
    ++head_commands_;
    if (motion_t_.size() < kMaxMotionTimes) motion_t_.push_back(now);
  });
}

void SimBot::apply(double now) noexcept {
  RobotCommandSample c;
  {
    std::lock_guard lock(mutex_);
    const bool held = estopped(now);
    for (int side = 0; side < 2; ++side) {
      const LimbRecord& rec = limbs_[static_cast<std::size_t>(side)];
      // Baxter's rule: no fresh command for hold_after_s, and the arm holds where it is.
      const bool fresh = rec.last_t >= 0.0 && now - rec.last_t <= options_.hold_after_s;
      c.qdot[static_cast<std::size_t>(side)] = fresh && !held ? rec.last : kinematics::JointVector::Zero();
    }
    if (has_head_target_ && !held) {
      const double lim = head_speed_ratio_ * head_vmax_;
      c.head_velocity = std::clamp((head_target_ - last_sample_.head_pan) / kHeadTauS, -lim, lim);
    }
  }
  // The world clamps each joint to its velocity limit and stops it at its position limits.
  sim_->command(c);
}

void SimBot::publish(double now) noexcept {
  RobotSample s;
  if (!sim_->read(s)) return;
  Dds& d = *dds_;
  const bool silent = options_.silent_at_s >= 0.0 && now >= options_.silent_at_s &&
                      now < options_.silent_at_s + options_.silent_for_s;
  {
    std::lock_guard lock(mutex_);
    last_sample_ = s;
  }
  if (!silent) {
    for (std::size_t k = 0; k < kJointCount; ++k) {
      const int i = d.slot[k];
      if (i < 0) {
        d.position[k] = 0.02;
        d.velocity[k] = 0.0;
      } else if (i == 14) {
        d.position[k] = s.head_pan;
        d.velocity[k] = 0.0;
      } else {
        d.position[k] = s.q[static_cast<std::size_t>(i / 7)][i % 7];
        d.velocity[k] = s.qdot[static_cast<std::size_t>(i / 7)][i % 7];
      }
    }
    // The faults a bridge might deliver, once each.
    if (options_.nan_at_s >= 0.0 && now >= options_.nan_at_s && !nan_sent_) {
      nan_sent_ = true;
      d.position[3] = std::numeric_limits<double>::quiet_NaN();
    } else if (options_.jump_at_s >= 0.0 && now >= options_.jump_at_s && !jump_sent_) {
      jump_sent_ = true;
      for (std::size_t k = 0; k < kJointCount; ++k) {
        if (d.slot[k] == 0) d.position[k] += 0.5;
      }
    }
    // The world's stamp (this process's CLOCK_MONOTONIC) as CLOCK_REALTIME, as Baxter stamps.
    const std::int64_t rt_ns =
        clock_.monotonic_at(s.stamp_t) + (DaemonClock::realtime_ns() - DaemonClock::monotonic_ns());
    d.msg.header.stamp.sec = static_cast<std::int32_t>(rt_ns / 1'000'000'000);
    d.msg.header.stamp.nanosec = static_cast<std::uint32_t>(rt_ns % 1'000'000'000);
    (void)d.js.write(d.msg);
    std::lock_guard lock(mutex_);
    ++joint_states_;
  }
  const bool held = estopped(now);
  baxter_core_msgs_msg_dds__AssemblyState_ st{};
  st.enabled = !held;
  st.stopped = held;
  st.error = false;
  const bool released = !held && (ever_estopped_.load(std::memory_order_relaxed) ||
                                  (options_.estop_at_s >= 0.0 && now >= options_.estop_at_s));
  st.estop_button = held ? 1 : released ? 3 : 0;  // PRESSED 1, RELEASED 3, UNPRESSED 0
  st.estop_source = held ? 1 : 0;                 // USER 1
  (void)d.state.write(st);
  baxter_core_msgs_msg_dds__HeadState_ hs{};
  hs.pan = s.head_pan;
  hs.isTurning = std::abs(sim_->last_applied().head_velocity) > 0.01;
  hs.isNodding = false;
  hs.isPanEnabled = !held;
  (void)d.head_state.write(hs);
}

void SimBot::run() noexcept {
  const double period = 1.0 / options_.publish_rate_hz;
  double next_publish = clock_.now();
  while (!stop_.load(std::memory_order_acquire)) {
    // Woken by a left-limb command or after 1 ms: commands are applied as they come.
    (void)dds_->left.wait(0.001);
    const double now = clock_.now();
    take_commands(now);
    apply(now);
    note_estop(now);
    if (now >= next_publish) {
      watch_turn(now);
      publish(now);
      next_publish += period;
      if (next_publish < now) next_publish = now + period;  // after a stall: no burst
    }
  }
}

SimBotReport SimBot::report() const {
  SimBotReport r;
  r.time_s = clock_.now();
  r.estopped = estopped(r.time_s);
  {
    std::lock_guard lock(mutex_);
    r.limbs = limbs_;
    r.head_commands = head_commands_;
    r.joint_states = joint_states_;
    r.motion_t = motion_t_;
    r.estop_t = estop_t_;
    r.release_t = release_t_;
    r.estop_valve = turn_estop_valve_;
    r.estop_valve_deg = turn_estop_deg_;
  }
  r.schedule = sim_->schedule_progress();
  r.collisions = r.schedule.collisions;
  r.arms_at_rest = r.schedule.arms_at_rest;
  sim_->with_world([&](const sim::World& w) {
    for (int p = 0, flat = 0; p < static_cast<int>(scene_.panels.size()); ++p) {
      for (int v = 0; v < static_cast<int>(scene_.panels[static_cast<std::size_t>(p)].valves.size());
           ++v, ++flat) {
        r.valve_angles_deg.emplace_back(sim::qualified_name(scene_, p, v),
                                        w.valve(flat).angle * 180.0 / M_PI);
      }
    }
    for (const sim::Collision& c : w.collisions()) {
      char line[160];
      std::string valve = "-";
      if (c.valve >= 0 && c.valve < static_cast<int>(r.valve_angles_deg.size()))
        valve = r.valve_angles_deg[static_cast<std::size_t>(c.valve)].first;
      std::snprintf(line, sizeof line, "%.2f s %s %s %s %s", c.time_s,
                    c.side == kinematics::Side::kLeft ? "left" : "right", sim::to_string(c.part),
                    sim::to_string(c.obstacle), valve.c_str());
      r.contacts.emplace_back(line);
    }
    return 0;
  });
  return r;
}

std::string to_json(const SimBotReport& r, bool with_motion) {
  std::ostringstream s;
  s.precision(9);
  s << "{\"time_s\": " << r.time_s << ", \"joint_states\": " << r.joint_states
    << ", \"head_commands\": " << r.head_commands << ", \"estopped\": " << (r.estopped ? "true" : "false")
    << ", \"estop_t\": " << r.estop_t << ", \"release_t\": " << r.release_t;
  if (!r.estop_valve.empty())
    s << ", \"estop_valve\": \"" << r.estop_valve << "\", \"estop_valve_deg\": " << r.estop_valve_deg;
  s << ", \"collisions\": " << r.collisions << ", \"arms_at_rest\": " << (r.arms_at_rest ? "true" : "false")
    << ", \"schedule\": {\"total\": " << r.schedule.total << ", \"done\": " << r.schedule.done
    << ", \"timed_out\": " << r.schedule.timed_out << "}, \"limbs\": {";
  for (int side = 0; side < 2; ++side) {
    const LimbRecord& l = r.limbs[static_cast<std::size_t>(side)];
    s << (side ? ", " : "") << "\"" << (side ? "right" : "left") << "\": {\"commands\": " << l.commands
      << ", \"other_modes\": " << l.other_modes << ", \"unknown_names\": " << l.unknown_names
      << ", \"nonzero_while_held\": " << l.nonzero_while_held << ", \"last_t\": " << l.last_t
      << ", \"last_max_abs\": " << l.last.cwiseAbs().maxCoeff() << ", \"last\": [";
    for (int j = 0; j < 7; ++j) s << (j ? ", " : "") << l.last[j];
    s << "]}";
  }
  s << "}, \"valves_deg\": {";
  for (std::size_t i = 0; i < r.valve_angles_deg.size(); ++i)
    s << (i ? ", " : "") << "\"" << r.valve_angles_deg[i].first << "\": " << r.valve_angles_deg[i].second;
  s << "}, \"contacts\": [";
  for (std::size_t i = 0; i < r.contacts.size(); ++i) s << (i ? ", " : "") << "\"" << r.contacts[i] << "\"";
  s << "], \"motions\": " << r.motion_t.size();
  if (with_motion) {
    s << ", \"motion_t\": [";
    s.precision(6);
    for (std::size_t i = 0; i < r.motion_t.size(); ++i) s << (i ? ", " : "") << r.motion_t[i];
    s << "]";
  }
  s << "}";
  return s.str();
}

}  // namespace valved
