#include "fsm/alignment.hpp"

#include <algorithm>
#include <cmath>

namespace fsm {

namespace {

Eigen::Matrix3d rot_x(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
}
Eigen::Matrix3d rot_y(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix();
}
Eigen::Matrix3d rot_z(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

}  // namespace

Eigen::Matrix3d aligned_camera_rotation() noexcept {
  Eigen::Matrix3d r;
  r.col(0) = -Eigen::Vector3d::UnitY();  // image right
  r.col(1) = -Eigen::Vector3d::UnitZ();  // image down
  r.col(2) = Eigen::Vector3d::UnitX();   // view direction
  return r;
}

kinematics::Pose looking_pose(double theta, double radius_m, double height_m, double pitch_rad) noexcept {
  kinematics::Pose p = kinematics::Pose::Identity();
  p.linear() = Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
               Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()).toRotationMatrix() *
               aligned_camera_rotation();
  p.translation() = Eigen::Vector3d(radius_m * std::cos(theta), radius_m * std::sin(theta), height_m);
  return p;
}

kinematics::Pose looking_pose_towards(double theta, const Eigen::Vector3d& valve_base, double distance_m,
                                      double max_radius_m, double height_lo_m, double height_hi_m,
                                      double pitch_rad) noexcept {
  const double out = std::hypot(valve_base.x(), valve_base.y());
  const double radius = std::clamp(out - distance_m * std::cos(pitch_rad), 0.0, max_radius_m);
  const double across = std::max(out - radius, 0.05);
  const double height = std::clamp(valve_base.z() + across * std::tan(pitch_rad), height_lo_m, height_hi_m);
  // Where the height had to give, the view tilts to keep the wheel on its axis.
  const double pitch = std::clamp(std::atan2(height - valve_base.z(), across), -0.5, 1.3);
  return looking_pose(theta, radius, height, pitch);
}

kinematics::Pose zoom_pose(const Eigen::Vector3d& valve_base, const Eigen::Vector3d& normal_base,
                           double distance_m, const Eigen::Vector3d& seen_from,
                           const Eigen::Matrix3d& current, double frontal_weight) noexcept {
  const Eigen::Vector3d n =
      normal_base.norm() > 1e-9 ? normal_base.normalized() : Eigen::Vector3d(-1.0, 0.0, 0.0);
  Eigen::Vector3d sight = seen_from - valve_base;
  sight = sight.norm() > 1e-6 ? sight.normalized() : n;
  // Between straight in along the line of sight (a short, reachable move) and the frontal view.
  Eigen::Vector3d u = frontal_weight * n + (1.0 - frontal_weight) * sight;
  u = u.norm() > 1e-6 ? u.normalized() : n;
  kinematics::Pose p = kinematics::Pose::Identity();
  // The smallest rotation taking the current view axis onto -u, applied to the current orientation.
  p.linear() = Eigen::Quaterniond::FromTwoVectors(current.col(2), -u).toRotationMatrix() * current;
  p.translation() = valve_base + distance_m * u;
  return p;
}

namespace {

/// The 2 * spoke_count orientations with z into the wheel and the fingers mid-gap.
template <class F>
void for_each_grip(const ValveEstimate& valve, int spoke_count, double led_spoke_offset_rad, F&& f) noexcept {
  const Eigen::Vector3d z = -valve.n_base.normalized();
  // The LED direction projected into the wheel plane, then turned to the middle of a gap.
  Eigen::Vector3d led = valve.led_base - valve.led_base.dot(z) * z;
  if (led.norm() < 1e-9) led = z.unitOrthogonal();
  led.normalize();
  const int spokes = spoke_count > 0 ? spoke_count : 4;
  const double gap = M_PI / spokes;
  // Fingers sit at +-y: the gripper is symmetric under a half turn, the wheel under 2 pi/spokes.
  for (int k = 0; k < 2 * spokes; ++k) {
    const double a = led_spoke_offset_rad + gap + (k / 2) * (2.0 * M_PI / spokes);
    const Eigen::Vector3d y = (k % 2 == 0 ? 1.0 : -1.0) * (Eigen::AngleAxisd(a, z) * led);
    Eigen::Matrix3d r;
    r.col(1) = y;
    r.col(2) = z;
    r.col(0) = y.cross(z);
    f(r);
  }
}

/// The roll about r's z from `current` (its z first turned onto r's z by the least rotation).
double roll_to(const Eigen::Matrix3d& current, const Eigen::Matrix3d& r) noexcept {
  const Eigen::Matrix3d aligned =
      Eigen::Quaterniond::FromTwoVectors(current.col(2), r.col(2)).toRotationMatrix() * current;
  return std::atan2(aligned.col(1).cross(r.col(1)).dot(r.col(2)), aligned.col(1).dot(r.col(1)));
}

}  // namespace

Grip gripper_rotation(const ValveEstimate& valve, int spoke_count, double led_spoke_offset_rad,
                      const Eigen::Matrix3d& current, const WristRoom& room) noexcept {
  // Preference: room for the turn, then a roll the servo can make, then the least rotation.
  Grip best, roomiest;
  double best_cost = 1e18, most_room = -1e18;
  for_each_grip(valve, spoke_count, led_spoke_offset_rad, [&](const Eigen::Matrix3d& r) {
    const double angle = Eigen::AngleAxisd(current.transpose() * r).angle();
    // The last joint may also reach the same orientation a whole turn round the other way.
    for (int wind = -1; wind <= 1; ++wind) {
      const double roll = roll_to(current, r) + 2.0 * M_PI * wind;
      const double q_at = room.q_now + room.axis_sign * roll;
      const double q_end = q_at + room.axis_sign * room.turn_rad;
      const double margin =
          std::min({q_at - room.lower, room.upper - q_at, q_end - room.lower, room.upper - q_end});
      const double cost =
          angle + 2.0 * M_PI * std::abs(wind) + (std::abs(roll) > kLargestServoRoll ? 10.0 : 0.0);
      if (margin >= room.min_margin && cost < best_cost) {
        best_cost = cost;
        best = {r, roll, true};
      }
      if (margin > most_room) {
        most_room = margin;
        roomiest = {r, roll, false};
      }
    }
  });
  return best.has_room ? best : roomiest;
}

Eigen::Matrix3d gripper_rotation(const ValveEstimate& valve, int spoke_count, double led_spoke_offset_rad,
                                 const Eigen::Matrix3d& current) noexcept {
  Eigen::Matrix3d best = Eigen::Matrix3d::Identity();
  double best_angle = 1e9;
  for_each_grip(valve, spoke_count, led_spoke_offset_rad, [&](const Eigen::Matrix3d& r) {
    const double angle = Eigen::AngleAxisd(current.transpose() * r).angle();
    if (angle < best_angle) {
      best_angle = angle;
      best = r;
    }
  });
  return best;
}

kinematics::Pose alignment_pose(const ValveEstimate& valve, double standoff_m,
                                const Eigen::Matrix3d& rotation) noexcept {
  kinematics::Pose p = kinematics::Pose::Identity();
  p.linear() = rotation;
  p.translation() = valve.p_base + standoff_m * valve.n_base.normalized();
  return p;
}

kinematics::Pose insertion_pose(const ValveEstimate& valve, double depth_m,
                                const Eigen::Matrix3d& rotation) noexcept {
  kinematics::Pose p = kinematics::Pose::Identity();
  p.linear() = rotation;
  p.translation() = valve.p_base - depth_m * valve.n_base.normalized();
  return p;
}

PaperAlignment paper_alignment(const Eigen::Vector3d& p0, double alpha, double beta, double phi, double d,
                               double d_y, double d_z) noexcept {
  PaperAlignment a;
  a.z_d = d * std::tan(alpha);                                           // eq. (4)
  a.y_d = d * std::tan(beta);                                            // eq. (4)
  a.p_be = p0 + Eigen::Vector3d(0.0, d_y + a.y_d, d_z + a.z_d);          // eq. (5)
  a.R_be = rot_y(M_PI / 2.0) * rot_x(beta) * rot_y(alpha) * rot_z(phi);  // eq. (6)
  return a;
}

void normal_angles(const Eigen::Vector3d& eta, double& alpha, double& beta) noexcept {
  // eq. (1): alpha = acos(eta_yz . y_c) - pi/2, eta_yz the unit projection on the y-z plane.
  const Eigen::Vector3d yz(0.0, eta.y(), eta.z());
  const Eigen::Vector3d xz(eta.x(), 0.0, eta.z());
  alpha = yz.norm() > 1e-12 ? std::acos(std::clamp(yz.normalized().y(), -1.0, 1.0)) - M_PI / 2.0 : 0.0;
  // eq. (2): beta = acos(eta_xz . x_c) - pi/2.
  beta = xz.norm() > 1e-12 ? std::acos(std::clamp(xz.normalized().x(), -1.0, 1.0)) - M_PI / 2.0 : 0.0;
}

}  // namespace fsm
