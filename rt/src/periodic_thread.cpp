#include "rt/periodic_thread.hpp"

#include <cerrno>
#include <stdexcept>
#include <system_error>

namespace rt {

namespace {
constexpr std::size_t kMinStack = 64 * 1024;
}

PeriodicThread::~PeriodicThread() {
  stop();
}

RtOutcome PeriodicThread::start(const ThreadConfig& config, CycleCallback callback) {
  if (joinable_)
    throw std::system_error(EBUSY, std::generic_category(), "rt::PeriodicThread already started");
  if (callback.function == nullptr) throw std::invalid_argument("rt::PeriodicThread: no callback");
  if (config.stack_bytes < kMinStack || config.stack_bytes < 4 * config.rt.prefault_stack_bytes) {
    throw std::invalid_argument(
        "rt::ThreadConfig: stack_bytes must be >= 64 KiB and >= 4x prefault_stack_bytes");
  }
  config_ = config;
  callback_ = callback;
  loop_ = std::make_unique<PeriodicLoop<MonotonicClock>>(clock_, config_.loop);  // validates loop
  stop_.store(false, std::memory_order_relaxed);
  phase_.store(0, std::memory_order_relaxed);
  running_.store(true, std::memory_order_release);
  poller_.reset();
  if (config_.rt.idle_poll) poller_ = std::make_unique<IdlePoller>(config_.rt.cpu);

  pthread_attr_t attr;
  pthread_attr_init(&attr);
  int rc = pthread_attr_setstacksize(&attr, config_.stack_bytes);
  if (rc == 0) rc = pthread_create(&thread_, &attr, &PeriodicThread::entry, this);
  pthread_attr_destroy(&attr);
  if (rc != 0) {
    running_.store(false, std::memory_order_release);
    poller_.reset();
    throw std::system_error(rc, std::generic_category(), "rt::PeriodicThread: pthread_create");
  }
  joinable_ = true;
  // Names are cosmetic; a refusal (name too long is truncated first) is not worth reporting.
  const std::string name = config_.name.substr(0, 15);
  pthread_setname_np(thread_, name.c_str());

  phase_.wait(0, std::memory_order_acquire);
  if (!outcome_.accepted()) join();
  return outcome_;
}

void* PeriodicThread::entry(void* self) noexcept {
  static_cast<PeriodicThread*>(self)->body();
  return nullptr;
}

void PeriodicThread::body() noexcept {
  try {
    outcome_ = RtSetup(config_.rt).apply_to_current_thread();
  } catch (...) {
    // Only std::bad_alloc can get here (the outcome's strings); without memory there is no RT.
    outcome_ = RtOutcome{};
    outcome_.mode = config_.rt.mode;
    outcome_.scheduling.state = RtState::kRefused;
    outcome_.scheduling.error = ENOMEM;
    outcome_.scheduling.request = "rt set-up";
    outcome_.scheduling.reason = "out of memory";
  }
  if (poller_) outcome_.idle_poll = poller_->item();
  const bool accepted = outcome_.accepted();
  phase_.store(1, std::memory_order_release);
  phase_.notify_all();
  if (accepted) {
    loop_->start();
    loop_->run(callback_, stop_, &summaries_);
  }
  running_.store(false, std::memory_order_release);
}

void PeriodicThread::join() {
  if (!joinable_) return;
  pthread_join(thread_, nullptr);
  joinable_ = false;
  poller_.reset();  // nothing left to keep awake for
}

void PeriodicThread::stop() {
  request_stop();
  join();
}

const LoopStats& PeriodicThread::stats() const {
  if (joinable_ || !loop_) throw std::logic_error("rt::PeriodicThread::stats(): thread not joined");
  return loop_->stats();
}

}  // namespace rt
