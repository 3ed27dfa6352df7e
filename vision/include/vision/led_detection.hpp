#pragma once
/// vision::LedDetection: the result of looking for a valve's four LEDs in one frame.

#include <array>
#include <cstdint>

#include <Eigen/Core>

namespace vision {

/// Why a frame did (or did not) give four LEDs.
enum class DetectReason : std::uint8_t {
  kFound = 0,
  kFewerThanFour,  ///< fewer than four LED candidates
  kAmbiguous,      ///< more than one set of four (paper mode: more than four candidates)
  kNotASquare,     ///< enough candidates, but no four form the projected square
  kBadImage,       ///< empty, not 8-bit BGR, or not the camera's size
};

/// "found", "fewer_than_four", "ambiguous", "not_a_square", "bad_image".
const char* to_string(DetectReason reason);

/// Four LED centres [px, distorted image] ordered as the model square of PoseEstimator:
/// top-left, top-right, bottom-right, bottom-left as seen in the image (clockwise on screen).
struct LedDetection {
  bool found = false;
  DetectReason reason = DetectReason::kFewerThanFour;
  // Zeroed: Eigen leaves its fixed-size vectors uninitialized, and copies of a not-found detection are read.
  std::array<Eigen::Vector2d, 4> points{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(),
                                        Eigen::Vector2d::Zero(),
                                        Eigen::Vector2d::Zero()};  ///< valid when found
  int candidates = 0;                                              ///< LED-like blobs considered
  bool tracked = false;       ///< found inside the tracking window (no full-frame search)
  bool recovered = false;     ///< fast mode: one LED was peeled out of a glare blob
  double square_error = 0.0;  ///< fast mode: metric misfit of the chosen square (0 = perfect)
};

}  // namespace vision
