#pragma once
/// What a vision thread hands the control core for one camera frame: plain, trivially copyable
/// data that crosses a lock-free queue by value. Camera-frame quantities only; the core moves
/// them into the base frame with the camera pose at the frame's capture time.

#include <cstdint>

#include <Eigen/Core>

namespace fsm {

enum class CameraId : std::uint8_t { kHead = 0, kLeftHand = 1, kRightHand = 2 };
inline constexpr int kCameras = 3;

struct CameraObservation {
  std::uint64_t seq = 0;     ///< frame number of this camera; 0: nothing yet
  double capture_t = 0.0;    ///< exposure time [s], on the control core's clock
  bool frame_ok = false;     ///< false: the frame was missing or garbage (nothing below is valid)
  int lit_sets = 0;          ///< sets of four lit LEDs found (1 = the valve; more breaks A1)
  bool in_roi = false;       ///< head camera: the set lies in the region R of Fig. 8
  double centre_u_px = 0.0;  ///< image position of the set's centre [px]
  double centre_v_px = 0.0;
  bool has_pose = false;                               ///< the fields below hold a pose estimate (sec. 3.2)
  Eigen::Vector3d p_cam = Eigen::Vector3d::Zero();     ///< wheel centre in the camera frame [m]
  Eigen::Vector3d n_cam = -Eigen::Vector3d::UnitZ();   ///< wheel normal, pointing toward the camera
  Eigen::Vector3d led_cam = Eigen::Vector3d::UnitX();  ///< unit vector from the centre to one LED
  double alpha = 0.0;                                  ///< eq. (1) [rad]
  double beta = 0.0;                                   ///< eq. (2) [rad]
  double phi = 0.0;                                    ///< eq. (3) [rad]
};

}  // namespace fsm
