#pragma once
/// vision::Measurement: what one camera frame told the vision thread, as a trivially copyable
/// value (the daemon's camera pipeline turns it into the observation its vision thread hands the
/// control thread through a wait-free latest-value box). Camera frame = OpenCV optical frame;
/// conventions of the pose fields as in vision/valve_pose.hpp.

#include <array>
#include <cstdint>
#include <type_traits>

#include "vision/led_detection.hpp"

namespace vision {

struct Measurement {
  std::int64_t stamp_ns = 0;   ///< capture time, set by the caller
  std::uint32_t sequence = 0;  ///< frame counter, set by the caller
  std::uint8_t camera = 0;     ///< caller's camera id (e.g. 0 head, 1 left hand, 2 right hand)
  bool found = false;          ///< four LEDs detected
  DetectReason reason = DetectReason::kFewerThanFour;
  bool tracked = false;  ///< found in the tracking window
  bool in_roi = false;   ///< the centre inside procedure.roi_band (Fig. 8)
  bool pose_valid = false;
  bool pose_ambiguous = false;
  std::array<std::array<double, 2>, 4> points_px{};  ///< TL, TR, BR, BL [px]
  std::array<double, 2> centre_px{};                 ///< mean of the four [px]
  std::array<double, 3> position_m{};                ///< valve centre, camera frame [m]
  std::array<double, 3> normal{};                    ///< eta, toward the camera
  std::array<double, 4> q_cam_valve{0, 0, 0, 1};     ///< orientation x y z w
  double distance_m = 0.0;
  double alpha_rad = 0.0;  ///< eq. (1)
  double beta_rad = 0.0;   ///< eq. (2)
  double gamma_rad = 0.0;  ///< Fig. 5
  double phi_rad = 0.0;    ///< eq. (3)
  double reprojection_px = 0.0;
};

static_assert(std::is_trivially_copyable_v<Measurement>, "Measurement is copied by value, never shared");

}  // namespace vision
