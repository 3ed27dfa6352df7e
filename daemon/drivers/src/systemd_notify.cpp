#include "daemon/drivers/systemd_notify.hpp"

#include <cstdlib>
#include <cstring>

#include <systemd/sd-daemon.h>

namespace valved {

std::string NotifyResult::describe() const {
  switch (kind) {
    case Kind::kSent:
      return "sent";
    case Kind::kNotUnderSystemd:
      return "not under systemd";
    case Kind::kSkipped:
      return "skipped";
    case Kind::kError: {
      char buffer[128];
      return std::string("error: ") + strerror_r(error, buffer, sizeof buffer);
    }
  }
  return "unknown";
}

SystemdNotifier::SystemdNotifier() {
  const char* socket = std::getenv("NOTIFY_SOCKET");
  active_ = socket != nullptr && *socket != '\0';
  std::uint64_t usec = 0;
  // > 0: enabled for this process; 0: disabled; < 0: malformed variables, treated as disabled.
  if (sd_watchdog_enabled(0, &usec) > 0) watchdog_ = std::chrono::microseconds(usec);
}

NotifyResult SystemdNotifier::send(std::string_view state) {
  NotifyResult r;
  if (!active_) return r;
  const std::string text(state);
  const int rc = sd_notify(0, text.c_str());
  if (rc > 0) {
    r.kind = NotifyResult::Kind::kSent;
  } else if (rc == 0) {
    r.kind = NotifyResult::Kind::kNotUnderSystemd;
  } else {
    r.kind = NotifyResult::Kind::kError;
    r.error = -rc;
  }
  return r;
}

NotifyResult SystemdNotifier::ready() {
  return send("READY=1");
}

NotifyResult SystemdNotifier::stopping() {
  return send("STOPPING=1");
}

NotifyResult SystemdNotifier::watchdog() {
  return send("WATCHDOG=1");
}

NotifyResult SystemdNotifier::status(std::string_view text) {
  std::string line = "STATUS=";
  line.reserve(line.size() + text.size());
  // sd_notify separates assignments by newlines: one in the text would start a bogus assignment.
  for (char c : text) line += (c == '\n' || c == '\r') ? ' ' : c;
  return send(line);
}

NotifyResult SystemdNotifier::watchdog_if_alive(std::uint64_t control_cycles, bool healthy) {
  const bool progressed = control_cycles > last_cycles_;
  last_cycles_ = control_cycles;
  if (!healthy || !progressed) {
    NotifyResult r;
    r.kind = NotifyResult::Kind::kSkipped;
    return r;
  }
  return watchdog();
}

}  // namespace valved
