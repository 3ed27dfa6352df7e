// Baxter's two-cameras-at-once limit as the serving side applies it.
#include "daemon/backends/camera/camera_stream_rule.hpp"

#include <gtest/gtest.h>

namespace {

using valved::camera_bit;
using valved::CameraMask;
using valved::CameraStreamRule;

constexpr CameraMask kHead = camera_bit(fsm::CameraId::kHead);
constexpr CameraMask kLeft = camera_bit(fsm::CameraId::kLeftHand);
constexpr CameraMask kRight = camera_bit(fsm::CameraId::kRightHand);

TEST(CameraStreamRule, StreamsWhatIsRequestedUpToTwo) {
  CameraStreamRule rule;
  EXPECT_EQ(rule.update(0), 0);
  EXPECT_EQ(rule.update(kLeft), kLeft);
  EXPECT_EQ(rule.update(kLeft | kHead), kLeft | kHead);
  EXPECT_EQ(rule.refused(), 0);
  EXPECT_EQ(rule.update(kHead), kHead);
}

TEST(CameraStreamRule, AThirdIsRefusedUntilOneOfTheTwoIsNoLongerRequested) {
  CameraStreamRule rule;
  EXPECT_EQ(rule.update(kLeft | kRight), kLeft | kRight);
  // The head asks too: the two streaming keep streaming, the head is refused.
  EXPECT_EQ(rule.update(kHead | kLeft | kRight), kLeft | kRight);
  EXPECT_EQ(rule.refused(), kHead);
  EXPECT_EQ(rule.update(kHead | kLeft | kRight), kLeft | kRight);
  // The right hand is let go: the head starts.
  EXPECT_EQ(rule.update(kHead | kLeft), kHead | kLeft);
  EXPECT_EQ(rule.refused(), 0);
  // All three at once from nothing: the first two in camera order.
  CameraStreamRule fresh;
  EXPECT_EQ(fresh.update(kHead | kLeft | kRight), kHead | kLeft);
  EXPECT_EQ(fresh.refused(), kRight);
  for (CameraMask m = 0; m < 8; ++m) EXPECT_LE(CameraStreamRule::count(fresh.update(m)), 2) << int{m};
}

TEST(CameraStreamRule, ALimitOfOneIsHonouredToo) {
  CameraStreamRule rule(1);
  EXPECT_EQ(rule.update(kHead | kRight), kHead);
  EXPECT_EQ(rule.update(kRight), kRight);
}

}  // namespace
