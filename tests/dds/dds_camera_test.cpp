// Cameras over DDS through the real path: ImageServer (the robot's side, the simulator's rendered
// frames) -> loopback DDS -> DdsCamera (the daemon's side), on participants with the loopback
// configuration (ctest sets CYCLONEDDS_URI). Topics carry the process id so parallel tests do not
// hear each other.
#include "daemon/backends/camera/dds_camera.hpp"

#include <chrono>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <dds/ddsi/ddsi_serdata.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include "daemon/backends/camera/camera_request.hpp"
#include "daemon/backends/camera/image_message.hpp"
#include "daemon/backends/camera/image_server.hpp"
#include "daemon/backends/sim/backend_sim.hpp"
#include "daemon/config/config.hpp"
#include "daemon/config/robot_loader.hpp"
#include "daemon/config/scene/scene_loader.hpp"
#include "daemon/dds/dds_error.hpp"

namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

/// Frames a camera gave, by capture time (what the server published), shared with the test.
struct FrameRecord {
  std::mutex mutex;
  std::deque<std::pair<double, cv::Mat>> frames;

  cv::Mat at(double t, double tolerance_s) {
    std::lock_guard lock(mutex);
    for (const auto& [ft, f] : frames)
      if (std::abs(ft - t) <= tolerance_s) return f;
    return {};
  }
};

class RecordingCamera final : public valved::CameraBackend {
 public:
  RecordingCamera(std::unique_ptr<valved::CameraBackend> inner, std::shared_ptr<FrameRecord> record)
      : inner_(std::move(inner)), record_(std::move(record)) {}
  bool grab(cv::Mat& out, double& t) override {
    if (!inner_->grab(out, t)) return false;
    std::lock_guard lock(record_->mutex);
    record_->frames.emplace_back(t, out.clone());
    if (record_->frames.size() > 60) record_->frames.pop_front();
    return true;
  }
  void close() noexcept override { inner_->close(); }
  std::string describe() const override { return "recording " + inner_->describe(); }

 private:
  std::unique_ptr<valved::CameraBackend> inner_;
  std::shared_ptr<FrameRecord> record_;
};

std::string unique(const std::string& name) {
  return "rt/test_" + std::to_string(::getpid()) + "/" + name;
}

/// A camera of `width` x `height` with the paper's intrinsics scaled to it.
void resize(valved::CameraConfig& c, int width, int height) {
  const double s = static_cast<double>(width) / c.width;
  c.fx *= s;
  c.fy *= s;
  c.cx *= s;
  c.cy *= s;
  c.width = width;
  c.height = height;
}

template <class P>
bool eventually(P pred, double timeout_s = 10.0) {
  const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (Clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(5ms);
  }
  return pred();
}

/// The simulator (its world thread running, so capture times advance) and the test's topics.
class DdsCameraTest : public ::testing::Test {
 protected:
  void build(int width = 0, int height = 0) {
    config_ = valved::load_config(VALVED_SOURCE_DIR "/etc/valved.yaml");
    for (valved::CameraConfig* c :
         {&config_.cameras.head, &config_.cameras.left_hand, &config_.cameras.right_hand}) {
      if (width > 0) resize(*c, width, height);
      c->device = "dds";
    }
    config_.cameras.head.topic = unique("head_camera/image");
    config_.cameras.left_hand.topic = unique("left_hand_camera/image");
    config_.cameras.right_hand.topic = unique("right_hand_camera/image");
    config_.cameras.request_topic = unique("camera_request");
    robot_ = std::make_unique<kinematics::RobotDescription>(valved::load_robot(config_));
    scene_ = std::make_unique<sim::Scene>(valved::load_scene(config_.backend.scene, *robot_));
    sim_ = std::make_unique<valved::SimBackend>(config_, *robot_, *scene_, 3, clock_);
    sim_->start();
    robot_side_ = std::make_unique<valved::DdsParticipant>(config_.dds);
  }
  void TearDown() override {
    servers_.clear();
    robot_side_.reset();
    if (sim_) sim_->stop();
  }

  valved::ImageServer& serve(fsm::CameraId id, std::shared_ptr<FrameRecord> record = nullptr) {
    std::unique_ptr<valved::CameraBackend> cam = sim_->camera(id);
    if (record) cam = std::make_unique<RecordingCamera>(std::move(cam), std::move(record));
    const valved::CameraConfig& c = camera(id);
    servers_.push_back(std::make_unique<valved::ImageServer>(*robot_side_, id, c.topic, std::move(cam),
                                                             clock_, config_.cameras.request_topic));
    servers_.back()->start();
    return *servers_.back();
  }
  const valved::CameraConfig& camera(fsm::CameraId id) const {
    return id == fsm::CameraId::kHead       ? config_.cameras.head
           : id == fsm::CameraId::kLeftHand ? config_.cameras.left_hand
                                            : config_.cameras.right_hand;
  }

  valved::Config config_;
  valved::DaemonClock clock_;
  std::unique_ptr<kinematics::RobotDescription> robot_;
  std::unique_ptr<sim::Scene> scene_;
  std::unique_ptr<valved::SimBackend> sim_;
  std::unique_ptr<valved::DdsParticipant> robot_side_;
  std::vector<std::unique_ptr<valved::ImageServer>> servers_;
};

TEST_F(DdsCameraTest, RenderedFramesArriveWithTheSamePixelsAndTheirCaptureTimeAndOnlyOnRequest) {
  build();  // Baxter's and the paper's 1280x800: 3 MB a frame, sent in fragments
  auto record = std::make_shared<FrameRecord>();
  valved::ImageServer& server = serve(fsm::CameraId::kLeftHand, record);
  auto daemon_side = std::make_shared<valved::DdsParticipant>(config_.dds);
  auto requests = std::make_shared<valved::CameraRequestWriter>(*daemon_side, config_.cameras.request_topic);
  valved::DdsCamera cam(daemon_side, requests, fsm::CameraId::kLeftHand, config_.cameras.left_hand, clock_,
                        0.5);

  // Not asked for: nothing is sent.
  cv::Mat frame;
  double t = 0.0;
  EXPECT_FALSE(cam.grab(frame, t));
  EXPECT_EQ(server.stats().published, 0u);
  EXPECT_FALSE(server.stats().streaming);

  cam.set_wanted(true);
  EXPECT_EQ(requests->wanted(), valved::camera_bit(fsm::CameraId::kLeftHand));
  int matched = 0;
  double last_t = -1.0;
  for (int attempt = 0; attempt < 40 && matched < 3; ++attempt) {
    if (!cam.grab(frame, t)) continue;
    const double now = clock_.now();
    ASSERT_EQ(frame.type(), CV_8UC3);
    ASSERT_EQ(frame.cols, 1280);
    ASSERT_EQ(frame.rows, 800);
    EXPECT_LE(t, now);
    EXPECT_GT(t, now - 2.0) << "capture time is not the frame's";
    EXPECT_GT(t, last_t);
    last_t = t;
    // The frame the simulator rendered at that capture time, to the pixel.
    const cv::Mat sent = record->at(t, 1e-4);
    ASSERT_FALSE(sent.empty()) << "no frame was captured at t = " << t;
    EXPECT_EQ(cv::norm(frame, sent, cv::NORM_INF), 0.0);
    double lo = 0, hi = 0;
    cv::minMaxLoc(frame.reshape(1), &lo, &hi);
    EXPECT_GT(hi - lo, 20.0) << "a blank frame";
    ++matched;
  }
  EXPECT_EQ(matched, 3);
  EXPECT_EQ(cam.rejects().total(), 0u);
  EXPECT_TRUE(server.stats().streaming);

  // No longer wanted: the server stops.
  cam.set_wanted(false);
  ASSERT_TRUE(eventually([&] { return !server.stats().streaming; }));
  const std::uint64_t sent = server.stats().published;
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(server.stats().published, sent);

  // Another requester asks for it, then goes away without a word (a daemon that died): the
  // robot streams while it is there, and stops once its writer is gone.
  auto lone = std::make_unique<valved::CameraRequestWriter>(*daemon_side, config_.cameras.request_topic);
  ASSERT_TRUE(lone->set(fsm::CameraId::kLeftHand, true));
  ASSERT_TRUE(eventually([&] { return server.stats().streaming; }));
  lone.reset();
  EXPECT_TRUE(eventually([&] { return !server.stats().streaming; }));
}

/// A raw Image_ writer, as a ROS 2 camera driver would be.
class RawImageWriter {
 public:
  RawImageWriter(const valved::DdsParticipant& p, const std::string& topic) {
    topic_ = valved::DdsEntity(
        dds_create_topic(p.get(), &sensor_msgs_msg_dds__Image__desc, topic.c_str(), nullptr, nullptr));
    dds_qos_t* q = dds_create_qos();
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
    const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
    dds_qset_data_representation(q, 1, &xcdr1);
    writer_ = valved::DdsEntity(dds_create_writer(p.get(), topic_.get(), q, nullptr));
    dds_delete_qos(q);
  }
  bool matched() const {
    dds_publication_matched_status_t s{};
    return dds_get_publication_matched_status(writer_.get(), &s) == 0 && s.current_count > 0;
  }
  /// Writes a w x h frame of `encoding` (channels bytes a pixel, rows of `step`), every byte
  /// f(x, y, channel), stamped `stamp`, with `extra` bytes more or fewer than step x h.
  template <class F>
  void write(int w, int h, const char* encoding, int channels, std::uint32_t step,
             builtin_interfaces_msg_dds__Time_ stamp, F f, int extra = 0) {
    std::vector<std::uint8_t> data(static_cast<std::size_t>(step) * h + extra, 0);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        for (int ch = 0; ch < channels; ++ch) {
          const std::size_t i =
              static_cast<std::size_t>(y) * step + static_cast<std::size_t>(x * channels + ch);
          if (i < data.size()) data[i] = f(x, y, ch);
        }
    valved::ImageMsg m{};
    m.header.stamp = stamp;
    m.header.frame_id = const_cast<char*>("head_camera");
    m.width = static_cast<std::uint32_t>(w);
    m.height = static_cast<std::uint32_t>(h);
    m.encoding = const_cast<char*>(encoding);
    m.step = step;
    m.data._buffer = data.data();
    m.data._length = static_cast<std::uint32_t>(data.size());
    m.data._maximum = m.data._length;
    ASSERT_EQ(dds_write(writer_.get(), &m), DDS_RETCODE_OK);
  }

 private:
  valved::DdsEntity topic_, writer_;
};

builtin_interfaces_msg_dds__Time_ stamp_now_minus(double s) {
  return valved::monotonic_to_stamp(valved::DaemonClock::monotonic_ns() - static_cast<std::int64_t>(s * 1e9),
                                    valved::DaemonClock::realtime_ns(), valved::DaemonClock::monotonic_ns());
}

TEST(DdsCamera, ReadsRgb8AndMono8AndCountsEachBadFrameByReason) {
  valved::Config config = valved::load_config(VALVED_SOURCE_DIR "/etc/valved.yaml");
  constexpr int kW = 64, kH = 40;
  valved::CameraConfig cc;
  cc.width = kW;
  cc.height = kH;
  cc.topic = unique("raw_camera/image");
  const valved::DaemonClock clock;
  auto part = std::make_shared<valved::DdsParticipant>(config.dds);
  valved::DdsCamera cam(part, nullptr, fsm::CameraId::kHead, cc, clock, 0.2);
  valved::DdsParticipant robot(config.dds);
  RawImageWriter w(robot, cc.topic);
  ASSERT_TRUE(eventually([&] { return w.matched(); }));

  cv::Mat frame;
  double t = 0.0;
  // Each until it is counted (a sample may still be on its way when a grab times out).
  auto expect_rejected = [&](valved::ImageReject reason, auto write) {
    write();
    const auto end = Clock::now() + 10s;
    while (cam.rejects().count(reason) == 0 && Clock::now() < end) EXPECT_FALSE(cam.grab(frame, t));
    EXPECT_EQ(cam.rejects().count(reason), 1u) << valved::to_string(reason);
  };
  auto byte = [](int x, int y, int ch) { return static_cast<std::uint8_t>(3 * x + 5 * y + 60 * ch); };
  const auto now = stamp_now_minus(0.0);
  expect_rejected(valved::ImageReject::kWrongSize,
                  [&] { w.write(kW / 2, kH / 2, "bgr8", 3, kW / 2 * 3, now, byte); });
  expect_rejected(valved::ImageReject::kBadEncoding,
                  [&] { w.write(kW, kH, "yuv422", 2, kW * 2, now, byte); });
  expect_rejected(valved::ImageReject::kBadStep, [&] { w.write(kW, kH, "rgb8", 3, kW * 3 - 3, now, byte); });
  expect_rejected(valved::ImageReject::kShortData,
                  [&] { w.write(kW, kH, "bgr8", 3, kW * 3, now, byte, -1); });
  expect_rejected(valved::ImageReject::kLongData, [&] { w.write(kW, kH, "mono8", 1, kW, now, byte, 16); });
  expect_rejected(valved::ImageReject::kBadStamp, [&] { w.write(kW, kH, "bgr8", 3, kW * 3, {0, 0}, byte); });
  expect_rejected(valved::ImageReject::kBadStamp, [] {});  // still one: nothing new came
  EXPECT_EQ(cam.rejects().total(), 6u);
  EXPECT_EQ(cam.rejected(), 6u);
  EXPECT_EQ(cam.frames(), 0u);

  // rgb8, captured 50 ms before it was sent: BGR pixels, and that capture time on our clock.
  const double expected_t = clock.now() - 0.05;
  w.write(kW, kH, "rgb8", 3, kW * 3, stamp_now_minus(0.05), byte);
  bool got = false;
  for (int i = 0; i < 50 && !got; ++i) got = cam.grab(frame, t);
  ASSERT_TRUE(got);
  EXPECT_NEAR(t, expected_t, 0.002);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      ASSERT_EQ(frame.at<cv::Vec3b>(y, x), cv::Vec3b(byte(x, y, 2), byte(x, y, 1), byte(x, y, 0)))
          << x << "," << y;
    }
  // mono8 with a padded step: grey.
  w.write(kW, kH, "mono8", 1, kW + 8, stamp_now_minus(0.0), byte);
  got = false;
  for (int i = 0; i < 50 && !got; ++i) got = cam.grab(frame, t);
  ASSERT_TRUE(got);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const std::uint8_t v = byte(x, y, 0);
      ASSERT_EQ(frame.at<cv::Vec3b>(y, x), cv::Vec3b(v, v, v)) << x << "," << y;
    }
  EXPECT_EQ(cam.frames(), 2u);
  EXPECT_EQ(cam.rejects().total(), 6u);
  const std::string counters = cam.counters();
  EXPECT_NE(counters.find("2 frames"), std::string::npos) << counters;
  EXPECT_NE(counters.find("wrong_size 1, bad_encoding 1, bad_step 1, short_data 1, long_data 1, bad_stamp 1"),
            std::string::npos)
      << counters;
}

/// The bytes a ROS 2 node on rmw_cyclonedds sends for sensor_msgs/Image (XCDR1 little endian,
/// fields in order) and those Cyclone sends for our Image_, which must be the same.
TEST(DdsCamera, ImageBytesMatchTheRos2Layout) {
  valved::Config config = valved::load_config(VALVED_SOURCE_DIR "/etc/valved.yaml");
  valved::DdsParticipant p(config.dds);
  const std::string topic = unique("layout/image");
  RawImageWriter w(p, topic);
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(q, 1, &xcdr1);
  const valved::DdsEntity t(
      dds_create_topic(p.get(), &sensor_msgs_msg_dds__Image__desc, topic.c_str(), nullptr, nullptr));
  const valved::DdsEntity reader(dds_create_reader(p.get(), t.get(), q, nullptr));
  dds_delete_qos(q);
  ASSERT_GT(reader.get(), 0);
  ASSERT_TRUE(eventually([&] { return w.matched(); }));
  // 3 x 2 rgb8 with a step of 10 (one padding byte a row), stamped 1700000000.000000123.
  w.write(3, 2, "rgb8", 3, 10, {1'700'000'000, 123},
          [](int x, int y, int ch) { return static_cast<std::uint8_t>(16 * y + 4 * x + ch + 1); });

  std::vector<std::uint8_t> want{0x00, 0x01, 0x00, 0x00};  // CDR_LE
  auto align = [&](std::size_t n) {
    while ((want.size() - 4) % n != 0) want.push_back(0);
  };
  auto u32 = [&](std::uint32_t v) {
    align(4);
    for (int i = 0; i < 4; ++i) want.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  };
  auto str = [&](const std::string& v) {
    u32(static_cast<std::uint32_t>(v.size() + 1));
    want.insert(want.end(), v.begin(), v.end());
    want.push_back(0);
  };
  u32(1'700'000'000);  // header.stamp.sec (int32)
  u32(123);            // header.stamp.nanosec
  str("head_camera");  // header.frame_id
  u32(2);              // height
  u32(3);              // width
  str("rgb8");         // encoding
  want.push_back(0);   // is_bigendian
  u32(10);             // step
  u32(20);             // data: length, then the bytes
  for (int y = 0; y < 2; ++y) {
    for (int x = 0; x < 3; ++x)
      for (int ch = 0; ch < 3; ++ch) want.push_back(static_cast<std::uint8_t>(16 * y + 4 * x + ch + 1));
    want.push_back(0);
  }

  std::vector<std::uint8_t> got;
  ASSERT_TRUE(eventually([&] {
    ddsi_serdata* sd = nullptr;
    dds_sample_info_t info;
    if (dds_takecdr(reader.get(), &sd, 1, &info, DDS_ANY_STATE) != 1) return false;
    got.resize(ddsi_serdata_size(sd));
    ddsi_serdata_to_ser(sd, 0, got.size(), got.data());
    ddsi_serdata_unref(sd);
    return true;
  }));
  char name[128] = {};
  dds_get_type_name(t.get(), name, sizeof name);
  EXPECT_STREQ(name, "sensor_msgs::msg::dds_::Image_");
  ASSERT_GE(got.size(), want.size());
  EXPECT_EQ(got[1], 0x01) << "not XCDR1 little-endian";
  EXPECT_EQ(std::vector<std::uint8_t>(got.begin() + 4, got.begin() + static_cast<long>(want.size())),
            std::vector<std::uint8_t>(want.begin() + 4, want.end()));
}

TEST(DdsCamera, CloseWakesAWaitingGrab) {
  valved::Config config = valved::load_config(VALVED_SOURCE_DIR "/etc/valved.yaml");
  valved::CameraConfig cc;
  cc.topic = unique("silent_camera/image");
  const valved::DaemonClock clock;
  valved::DdsCamera cam(std::make_shared<valved::DdsParticipant>(config.dds), nullptr, fsm::CameraId::kHead,
                        cc, clock, 60.0);
  std::atomic<bool> returned{false}, result{true};
  const auto start = Clock::now();
  std::thread grabber([&] {
    cv::Mat f;
    double t = 0;
    result = cam.grab(f, t);
    returned = true;
  });
  std::this_thread::sleep_for(100ms);
  EXPECT_FALSE(returned.load());
  cam.close();
  grabber.join();
  EXPECT_FALSE(result.load());
  EXPECT_LT(Clock::now() - start, 10s);
  cv::Mat f;
  double t = 0;
  EXPECT_FALSE(cam.grab(f, t));
}

TEST_F(DdsCameraTest, AtMostTwoCamerasStreamAndAThirdIsServedOnlyWhenOneIsLetGo) {
  build(160, 100);
  std::array<valved::ImageServer*, 3> servers{};
  for (int c = 0; c < 3; ++c) servers[static_cast<std::size_t>(c)] = &serve(static_cast<fsm::CameraId>(c));
  // The daemon's side as main builds it: one participant, one request writer, three cameras.
  valved::DdsCameras daemon_side(config_, clock_);
  std::array<std::unique_ptr<valved::CameraBackend>, 3> cams;
  for (int c = 0; c < 3; ++c)
    cams[static_cast<std::size_t>(c)] = daemon_side.camera(static_cast<fsm::CameraId>(c));
  auto streaming = [&] {
    int n = 0;
    for (auto* s : servers) n += s->stats().streaming ? 1 : 0;
    return n;
  };
  auto receives = [&](int c, double within_s) {
    cv::Mat f;
    double t = 0;
    const auto end = Clock::now() + std::chrono::duration<double>(within_s);
    while (Clock::now() < end) {
      if (cams[static_cast<std::size_t>(c)]->grab(f, t)) return true;
    }
    return false;
  };
  cams[1]->set_wanted(true);  // left hand, then the head
  ASSERT_TRUE(receives(1, 10.0));
  cams[0]->set_wanted(true);
  ASSERT_TRUE(receives(0, 10.0));
  cams[2]->set_wanted(true);  // a third: refused
  EXPECT_EQ(daemon_side.requests().wanted(), 7);
  ASSERT_TRUE(eventually([&] { return servers[2]->stats().refused >= 1; }));
  EXPECT_FALSE(receives(2, 1.0));
  EXPECT_FALSE(servers[2]->stats().streaming);
  EXPECT_EQ(servers[2]->stats().published, 0u);
  EXPECT_LE(streaming(), 2);
  EXPECT_TRUE(receives(0, 5.0));
  EXPECT_TRUE(receives(1, 5.0));

  cams[0]->set_wanted(false);  // the head is let go: the right hand starts
  EXPECT_TRUE(receives(2, 10.0));
  EXPECT_TRUE(eventually([&] { return !servers[0]->stats().streaming; }));
  EXPECT_LE(streaming(), 2);
  EXPECT_TRUE(servers[1]->stats().streaming);
  EXPECT_TRUE(servers[2]->stats().streaming);
}

}  // namespace
