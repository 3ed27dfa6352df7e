// sensor_msgs Image_ -> BGR (bgr8, rgb8, mono8), every rejection reason, the stamp conversion,
// and the camera topic keys of the config. Pure: no participant.
#include "daemon/backends/camera/image_message.hpp"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include <gtest/gtest.h>

#include "daemon/backends/camera/camera_request.hpp"
#include "daemon/config/config.hpp"
#include "daemon/config/config_error.hpp"
#include "scratch_etc.hpp"

namespace {

using valved::ImageMsg;
using valved::ImageReject;

constexpr int kW = 8;
constexpr int kH = 5;

/// An Image_ over `data` (which must outlive it).
ImageMsg message(std::vector<std::uint8_t>& data, const char* encoding, std::uint32_t step, int w = kW,
                 int h = kH) {
  ImageMsg m{};
  m.header.stamp.sec = 1'700'000'000;
  m.header.frame_id = const_cast<char*>("head_camera");
  m.width = static_cast<std::uint32_t>(w);
  m.height = static_cast<std::uint32_t>(h);
  m.encoding = const_cast<char*>(encoding);
  m.step = step;
  m.data._buffer = data.data();
  m.data._length = static_cast<std::uint32_t>(data.size());
  m.data._maximum = m.data._length;
  return m;
}

/// Pixel (x, y) as (b, g, r) numbers that differ per channel and per pixel.
std::array<std::uint8_t, 3> bgr_at(int x, int y) {
  return {static_cast<std::uint8_t>(10 * x + y), static_cast<std::uint8_t>(100 + x),
          static_cast<std::uint8_t>(200 + y)};
}

TEST(ImageMessage, Bgr8WithAPaddedStepIsCopiedRowByRow) {
  const std::uint32_t step = kW * 3 + 5;  // padding at each row's end, as some drivers send
  std::vector<std::uint8_t> data(step * kH, 0xEE);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) std::memcpy(&data[y * step + 3 * x], bgr_at(x, y).data(), 3);
  const ImageMsg m = message(data, "bgr8", step);
  cv::Mat out;
  ASSERT_EQ(valved::image_to_bgr(m, kW, kH, out), ImageReject::kNone);
  ASSERT_EQ(out.type(), CV_8UC3);
  ASSERT_EQ(out.cols, kW);
  ASSERT_EQ(out.rows, kH);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const auto want = bgr_at(x, y);
      const auto got = out.at<cv::Vec3b>(y, x);
      EXPECT_EQ(got[0], want[0]) << x << "," << y;
      EXPECT_EQ(got[1], want[1]) << x << "," << y;
      EXPECT_EQ(got[2], want[2]) << x << "," << y;
    }
}

TEST(ImageMessage, Rgb8IsSwappedToBgr) {
  std::vector<std::uint8_t> data(kW * 3 * kH);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const auto p = bgr_at(x, y);
      const std::size_t i = static_cast<std::size_t>(y * kW * 3 + 3 * x);
      data[i] = p[2];  // r
      data[i + 1] = p[1];
      data[i + 2] = p[0];  // b
    }
  cv::Mat out;
  ASSERT_EQ(valved::image_to_bgr(message(data, "rgb8", kW * 3), kW, kH, out), ImageReject::kNone);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      EXPECT_EQ(out.at<cv::Vec3b>(y, x), cv::Vec3b(bgr_at(x, y).data())) << x << "," << y;
}

TEST(ImageMessage, Mono8BecomesGreyBgr) {
  std::vector<std::uint8_t> data(kW * kH);
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<std::uint8_t>(7 * i);
  cv::Mat out;
  ASSERT_EQ(valved::image_to_bgr(message(data, "mono8", kW), kW, kH, out), ImageReject::kNone);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const std::uint8_t v = data[static_cast<std::size_t>(y * kW + x)];
      EXPECT_EQ(out.at<cv::Vec3b>(y, x), cv::Vec3b(v, v, v)) << x << "," << y;
    }
}

TEST(ImageMessage, EachBadFrameIsRejectedWithItsReasonAndLeavesTheOutputAlone) {
  std::vector<std::uint8_t> good(kW * 3 * kH, 1);
  std::vector<std::uint8_t> short_data(kW * 3 * kH - 1, 1);
  std::vector<std::uint8_t> long_data(kW * 3 * kH + 3, 1);
  std::vector<std::uint8_t> mono_as_bgr(kW * kH, 1);
  std::vector<std::uint8_t> wrong(9 * 3 * kH, 1);
  struct Case {
    ImageMsg msg;
    ImageReject want;
  };
  ImageMsg no_buffer = message(good, "bgr8", kW * 3);
  no_buffer.data._buffer = nullptr;
  const Case cases[] = {
      {message(wrong, "bgr8", 9 * 3, 9, kH), ImageReject::kWrongSize},
      {message(good, "bgr8", kW * 3, kW, kH + 1), ImageReject::kWrongSize},
      {message(good, "bgra8", kW * 3), ImageReject::kBadEncoding},
      {message(good, "16UC1", kW * 3), ImageReject::kBadEncoding},
      {message(good, "", kW * 3), ImageReject::kBadEncoding},
      {message(mono_as_bgr, "bgr8", kW), ImageReject::kBadStep},
      {message(good, "rgb8", kW * 3 - 1), ImageReject::kBadStep},
      {message(short_data, "bgr8", kW * 3), ImageReject::kShortData},
      {no_buffer, ImageReject::kShortData},
      {message(long_data, "bgr8", kW * 3), ImageReject::kLongData},
  };
  cv::Mat out(kH, kW, CV_8UC3, cv::Scalar(9, 8, 7));
  for (const Case& c : cases) {
    EXPECT_EQ(valved::image_to_bgr(c.msg, kW, kH, out), c.want)
        << c.msg.width << "x" << c.msg.height << " " << c.msg.encoding << " step " << c.msg.step << " bytes "
        << c.msg.data._length;
    EXPECT_EQ(out.at<cv::Vec3b>(0, 0), cv::Vec3b(9, 8, 7));
  }
  ImageMsg null_encoding = message(good, "bgr8", kW * 3);
  null_encoding.encoding = nullptr;
  EXPECT_EQ(valved::check_image(null_encoding, kW, kH), ImageReject::kBadEncoding);
  EXPECT_EQ(valved::check_image(message(good, "bgr8", kW * 3), kW, kH), ImageReject::kNone);
}

TEST(ImageMessage, ReasonsPrintAsWordsAndTheDescriptionGivesTheNumbers) {
  EXPECT_STREQ(valved::to_string(ImageReject::kWrongSize), "wrong_size");
  EXPECT_STREQ(valved::to_string(ImageReject::kBadEncoding), "bad_encoding");
  EXPECT_STREQ(valved::to_string(ImageReject::kBadStep), "bad_step");
  EXPECT_STREQ(valved::to_string(ImageReject::kShortData), "short_data");
  EXPECT_STREQ(valved::to_string(ImageReject::kLongData), "long_data");
  EXPECT_STREQ(valved::to_string(ImageReject::kBadStamp), "bad_stamp");
  std::vector<std::uint8_t> data(640 * 3 * 400);
  const ImageMsg m = message(data, "bgr8", 640 * 3, 640, 400);
  EXPECT_EQ(valved::describe_reject(m, ImageReject::kWrongSize, 1280, 800),
            "wrong_size: 640x400, expected 1280x800");

  valved::ImageRejectCounts counts;
  EXPECT_EQ(counts.describe(), "none");
  counts.add(ImageReject::kBadStep);
  counts.add(ImageReject::kWrongSize);
  counts.add(ImageReject::kWrongSize);
  EXPECT_EQ(counts.total(), 3u);
  EXPECT_EQ(counts.describe(), "wrong_size 2, bad_step 1");
}

TEST(ImageMessage, StampsBecomeMonotonicInstantsAndBackAndBadOnesAreRejected) {
  const std::int64_t real_now = 1'700'000'000'500'000'000;  // 1.7e9 s + 0.5 s
  const std::int64_t mono_now = 42'000'000'000;
  std::int64_t mono = 0;
  // 30 ms ago on the sender's clock is 30 ms ago here.
  ASSERT_EQ(valved::stamp_to_monotonic(1'700'000'000, 470'000'000, real_now, mono_now, mono),
            ImageReject::kNone);
  EXPECT_EQ(mono, mono_now - 30'000'000);
  const auto back = valved::monotonic_to_stamp(mono, real_now, mono_now);
  EXPECT_EQ(back.sec, 1'700'000'000);
  EXPECT_EQ(back.nanosec, 470'000'000u);
  // Slightly ahead (clocks a little apart): taken as now, never a negative age.
  ASSERT_EQ(valved::stamp_to_monotonic(1'700'000'000, 600'000'000, real_now, mono_now, mono),
            ImageReject::kNone);
  EXPECT_EQ(mono, mono_now);
  // Far ahead, zero, or a malformed nanosecond field.
  EXPECT_EQ(valved::stamp_to_monotonic(1'700'000'001, 500'000'000, real_now, mono_now, mono),
            ImageReject::kBadStamp);
  EXPECT_EQ(valved::stamp_to_monotonic(0, 0, real_now, mono_now, mono), ImageReject::kBadStamp);
  EXPECT_EQ(valved::stamp_to_monotonic(1'700'000'000, 1'000'000'000, real_now, mono_now, mono),
            ImageReject::kBadStamp);
  EXPECT_EQ(valved::stamp_to_monotonic(-5, 0, real_now, mono_now, mono), ImageReject::kBadStamp);
}

TEST(ImageMessage, ABgrFrameBecomesABgr8SampleOverItsPixels) {
  cv::Mat frame(kH, kW, CV_8UC3);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) frame.at<cv::Vec3b>(y, x) = cv::Vec3b(bgr_at(x, y).data());
  valved::BgrImageMessage m("left_hand_camera");
  EXPECT_FALSE(m.set(cv::Mat(), {}));
  EXPECT_FALSE(m.set(cv::Mat(kH, kW, CV_8UC1), {}));
  ASSERT_TRUE(m.set(frame, {12, 34}));
  const ImageMsg& s = m.sample();
  EXPECT_STREQ(s.encoding, "bgr8");
  EXPECT_STREQ(s.header.frame_id, "left_hand_camera");
  EXPECT_EQ(s.header.stamp.sec, 12);
  EXPECT_EQ(s.header.stamp.nanosec, 34u);
  EXPECT_EQ(s.step, static_cast<std::uint32_t>(kW * 3));
  EXPECT_EQ(s.data._buffer, frame.data);  // no copy
  cv::Mat back;
  ASSERT_EQ(valved::image_to_bgr(s, kW, kH, back), ImageReject::kNone);
  EXPECT_EQ(cv::norm(back, frame, cv::NORM_INF), 0.0);
  // A region of a larger frame (not continuous) is copied, then sent the same.
  cv::Mat big(kH + 2, kW + 4, CV_8UC3, cv::Scalar(0, 0, 0));
  frame.copyTo(big(cv::Rect(2, 1, kW, kH)));
  ASSERT_TRUE(m.set(big(cv::Rect(2, 1, kW, kH)), {1, 0}));
  ASSERT_EQ(valved::image_to_bgr(m.sample(), kW, kH, back), ImageReject::kNone);
  EXPECT_EQ(cv::norm(back, frame, cv::NORM_INF), 0.0);
}

TEST(CameraNames, BaxtersNamesMapToTheCamerasAndNothingElse) {
  EXPECT_STREQ(valved::baxter_camera_name(fsm::CameraId::kHead), "head_camera");
  EXPECT_STREQ(valved::baxter_camera_name(fsm::CameraId::kLeftHand), "left_hand_camera");
  EXPECT_STREQ(valved::baxter_camera_name(fsm::CameraId::kRightHand), "right_hand_camera");
  for (int c = 0; c < fsm::kCameras; ++c) {
    const auto id = static_cast<fsm::CameraId>(c);
    EXPECT_EQ(valved::camera_from_name(valved::baxter_camera_name(id)), id);
  }
  EXPECT_FALSE(valved::camera_from_name("head"));
  EXPECT_FALSE(valved::camera_from_name(nullptr));
}

class CameraTopicConfig : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = daemon_test::scratch_etc("valved-camera-topics"); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string write(const std::string& text) {
    const auto p = dir_ / "cams.yaml";
    std::ofstream(p) << text;
    return p.string();
  }
  std::filesystem::path dir_;
};

TEST_F(CameraTopicConfig, TopicsDefaultToBaxtersAndAreSetPerCamera) {
  const valved::Config d = valved::load_config(write("{}\n"));
  EXPECT_EQ(d.cameras.head.topic, "rt/cameras/head_camera/image");
  EXPECT_EQ(d.cameras.left_hand.topic, "rt/cameras/left_hand_camera/image");
  EXPECT_EQ(d.cameras.right_hand.topic, "rt/cameras/right_hand_camera/image");
  EXPECT_EQ(d.cameras.request_topic, "rt/valved/camera_request");
  const valved::Config c =
      valved::load_config(write("cameras:\n  left_hand:\n    device: dds\n    topic: rt/robot2/left/image\n  "
                                "request_topic: rt/r2/req\n"));
  EXPECT_EQ(c.cameras.left_hand.device, "dds");
  EXPECT_EQ(c.cameras.left_hand.topic, "rt/robot2/left/image");
  EXPECT_EQ(c.cameras.head.topic, "rt/cameras/head_camera/image");
  EXPECT_EQ(c.cameras.request_topic, "rt/r2/req");
}

TEST_F(CameraTopicConfig, ABadTopicNameIsAnErrorWithFileLineAndKey) {
  const std::string f = write("cameras:\n  head:\n    device: dds\n    topic: rt//cameras image\n");
  try {
    (void)valved::load_config(f);
    FAIL() << "accepted a bad topic";
  } catch (const valved::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(f + ":4: cameras.head.topic: not a DDS topic name"),
              std::string::npos)
        << e.what();
  }
  const std::string g = write("cameras:\n  request_topic: /valved/req\n");
  try {
    (void)valved::load_config(g);
    FAIL() << "accepted a bad request topic";
  } catch (const valved::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(g + ":2: cameras.request_topic:"), std::string::npos) << e.what();
  }
}

}  // namespace
