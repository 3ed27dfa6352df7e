#include "daemon/backends/camera/dds_camera.hpp"

#include <array>
#include <cstdio>

#include "camera_dds.hpp"
#include "daemon/backends/camera/image_message.hpp"
#include "daemon/dds/dds_error.hpp"

namespace valved {

namespace {

constexpr int kBatch = 4;
constexpr auto kLogEvery = std::chrono::seconds(10);

}  // namespace

DdsCamera::DdsCamera(std::shared_ptr<DdsParticipant> participant,
                     std::shared_ptr<CameraRequestWriter> requests, fsm::CameraId id,
                     const CameraConfig& camera, const DaemonClock& clock, double grab_timeout_s)
    : participant_(std::move(participant)),
      requests_(std::move(requests)),
      id_(id),
      topic_(camera.topic),
      width_(camera.width),
      height_(camera.height),
      clock_(clock),
      timeout_ns_(static_cast<dds_duration_t>(grab_timeout_s * 1e9)) {
  const dds_entity_t p = participant_->get();
  topic_entity_ = camera_dds::topic(p, sensor_msgs_msg_dds__Image__desc, topic_);
  const DdsQos qos = camera_dds::image_qos();
  reader_ =
      DdsEntity(dds_check(dds_create_reader(p, topic_entity_.get(), qos.get(), nullptr), topic_.c_str()));
  condition_ = DdsEntity(dds_check(dds_create_readcondition(reader_.get(), DDS_ANY_STATE), "readcondition"));
  guard_ = DdsEntity(dds_check(dds_create_guardcondition(p), "guardcondition"));
  waitset_ = DdsEntity(dds_check(dds_create_waitset(p), "dds_create_waitset"));
  dds_check(dds_waitset_attach(waitset_.get(), condition_.get(), 0), "dds_waitset_attach");
  dds_check(dds_waitset_attach(waitset_.get(), guard_.get(), 1), "dds_waitset_attach");
}

DdsCamera::~DdsCamera() {
  close();
  if (requests_) (void)requests_->set(id_, false);
  // The waitset before what it waits on.
  waitset_.reset();
}

bool DdsCamera::grab(cv::Mat& out_bgr, double& capture_t) {
  const dds_time_t deadline = dds_time() + timeout_ns_;
  while (!closed_.load(std::memory_order_acquire)) {
    if (take_newest(out_bgr, capture_t)) return true;
    const dds_duration_t left = deadline - dds_time();
    if (left <= 0) break;
    std::array<dds_attach_t, 2> triggered{};
    if (dds_waitset_wait(waitset_.get(), triggered.data(), triggered.size(), left) < 0) break;
  }
  return false;
}

bool DdsCamera::take_newest(cv::Mat& out_bgr, double& capture_t) {
  std::array<void*, kBatch> buf{};
  std::array<dds_sample_info_t, kBatch> info{};
  bool got = false;
  dds_return_t n = 0;
  while ((n = dds_take(reader_.get(), buf.data(), info.data(), kBatch, kBatch)) > 0) {
    const std::int64_t real_now = DaemonClock::realtime_ns();
    const std::int64_t mono_now = DaemonClock::monotonic_ns();
    // The newest usable sample of this batch is the one converted; the others are only checked.
    int newest = -1;
    std::int64_t newest_mono = 0;
    for (int i = 0; i < n; ++i) {
      if (!info[static_cast<std::size_t>(i)].valid_data) continue;
      const auto& msg = *static_cast<const ImageMsg*>(buf[static_cast<std::size_t>(i)]);
      ImageReject r = check_image(msg, width_, height_);
      std::int64_t mono = 0;
      if (r == ImageReject::kNone)
        r = stamp_to_monotonic(msg.header.stamp.sec, msg.header.stamp.nanosec, real_now, mono_now, mono);
      if (r != ImageReject::kNone) {
        rejects_.add(r);
        log_reject(describe_reject(msg, r, width_, height_));
        continue;
      }
      if (newest >= 0) superseded_.fetch_add(1, std::memory_order_relaxed);
      newest = i;
      newest_mono = mono;
    }
    if (newest >= 0) {
      const auto& msg = *static_cast<const ImageMsg*>(buf[static_cast<std::size_t>(newest)]);
      if (got) superseded_.fetch_add(1, std::memory_order_relaxed);
      got = image_to_bgr(msg, width_, height_, out_bgr) == ImageReject::kNone;
      capture_t = clock_.at(newest_mono);
    }
    dds_return_loan(reader_.get(), buf.data(), n);
    if (n < kBatch) break;
  }
  if (got) frames_.fetch_add(1, std::memory_order_relaxed);
  return got;
}

void DdsCamera::log_reject(const std::string& what) {
  const auto now = std::chrono::steady_clock::now();
  if (now < next_log_) return;
  next_log_ = now + kLogEvery;
  std::fprintf(stderr, "valved: camera %s (%s): frame rejected, %s (rejected so far: %s)\n",
               baxter_camera_name(id_), topic_.c_str(), what.c_str(), rejects_.describe().c_str());
}

void DdsCamera::close() noexcept {
  closed_.store(true, std::memory_order_release);
  if (guard_) (void)dds_set_guardcondition(guard_.get(), true);
}

void DdsCamera::set_wanted(bool wanted) noexcept {
  if (wanted) {
    // Frames that waited while the camera was not wanted are old: the next grab waits for a new one.
    std::array<void*, kBatch> buf{};
    std::array<dds_sample_info_t, kBatch> info{};
    dds_return_t n = 0;
    while ((n = dds_take(reader_.get(), buf.data(), info.data(), kBatch, kBatch)) > 0) {
      for (int i = 0; i < n; ++i) {
        if (info[static_cast<std::size_t>(i)].valid_data) superseded_.fetch_add(1, std::memory_order_relaxed);
      }
      dds_return_loan(reader_.get(), buf.data(), n);
      if (n < kBatch) break;
    }
  }
  if (requests_) (void)requests_->set(id_, wanted);
}

std::string DdsCamera::counters() const {
  return std::to_string(frames()) + " frames, " + std::to_string(superseded()) +
         " superseded, rejected: " + rejects_.describe();
}

DdsCameras::DdsCameras(const Config& config, const DaemonClock& clock)
    : cameras_(config.cameras),
      clock_(clock),
      participant_(std::make_shared<DdsParticipant>(config.dds)),
      requests_(std::make_shared<CameraRequestWriter>(*participant_, config.cameras.request_topic)) {}

std::unique_ptr<CameraBackend> DdsCameras::camera(fsm::CameraId id) const {
  const CameraConfig& c = id == fsm::CameraId::kHead       ? cameras_.head
                          : id == fsm::CameraId::kLeftHand ? cameras_.left_hand
                                                           : cameras_.right_hand;
  return std::make_unique<DdsCamera>(participant_, requests_, id, c, clock_);
}

}  // namespace valved
