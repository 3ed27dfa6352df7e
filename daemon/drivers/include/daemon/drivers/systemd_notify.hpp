#pragma once
/// Talking to systemd (sd_notify): READY when serving, STATUS with the current step, WATCHDOG pings
/// gated on the control thread's progress, STOPPING on shutdown. Without NOTIFY_SOCKET (not under
/// systemd, or Type= not notify) every call is a no-op. Errors are values, never exceptions.

#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>

namespace valved {

/// The outcome of one notification.
struct NotifyResult {
  enum class Kind { kSent, kNotUnderSystemd, kSkipped, kError };
  Kind kind = Kind::kNotUnderSystemd;  ///< sent, no socket, deliberately not sent, or failed
  int error = 0;                       ///< errno when kind == kError

  bool ok() const noexcept { return kind != Kind::kError; }  ///< nothing went wrong
  /// "sent", "not under systemd", "skipped" or "error: <strerror>".
  std::string describe() const;
};

/// sd_notify for the daemon. Not RT-safe (a socket send per call, strings): call it from the status
/// thread, never from the control thread.
class SystemdNotifier {
 public:
  /// Reads NOTIFY_SOCKET and the watchdog settings (WATCHDOG_USEC/WATCHDOG_PID) once.
  SystemdNotifier();

  /// True when started by systemd with a notification socket.
  bool active() const noexcept { return active_; }

  /// The watchdog interval systemd expects pings within (WatchdogSec=); zero when disabled.
  std::chrono::microseconds watchdog_interval() const noexcept { return watchdog_; }

  NotifyResult ready();                        ///< READY=1: start-up done, the control loop runs
  NotifyResult status(std::string_view text);  ///< STATUS=<text> (one line; newlines become spaces)
  NotifyResult stopping();                     ///< STOPPING=1: shutdown begun
  NotifyResult watchdog();                     ///< WATCHDOG=1, unconditionally

  /// WATCHDOG=1 only if the control loop has run cycles since the last call (control_cycles grew)
  /// and reports itself healthy; otherwise kSkipped, so a stalled or faulted loop lets systemd's
  /// watchdog fire and restart the service. Call it at least twice per watchdog_interval().
  NotifyResult watchdog_if_alive(std::uint64_t control_cycles, bool healthy);

  /// Any sd_notify state string, e.g. "RELOADING=1".
  NotifyResult send(std::string_view state);

 private:
  bool active_ = false;
  std::chrono::microseconds watchdog_{0};
  std::uint64_t last_cycles_ = 0;
};

}  // namespace valved
