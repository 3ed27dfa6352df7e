// SystemdNotifier against a real notification socket, as systemd would provide it.
#include "daemon/drivers/systemd_notify.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

namespace {

namespace fs = std::filesystem;

// A datagram socket standing in for systemd's NOTIFY_SOCKET.
class FakeSystemd {
 public:
  FakeSystemd() {
    path_ = (fs::temp_directory_path() / ("valved-notify-" + std::to_string(getpid()))).string();
    ::unlink(path_.c_str());
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path_.c_str(), sizeof addr.sun_path - 1);
    bound_ = fd_ >= 0 && bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
    timeval tv{1, 0};
    setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  }
  ~FakeSystemd() {
    if (fd_ >= 0) close(fd_);
    ::unlink(path_.c_str());
  }
  bool bound() const { return bound_; }
  const std::string& path() const { return path_; }
  // The next datagram, or "" after a 1 s timeout; nonblocking with wait=false.
  std::string receive(bool wait = true) {
    char buffer[4096];
    const ssize_t n = recv(fd_, buffer, sizeof buffer, wait ? 0 : MSG_DONTWAIT);
    return n > 0 ? std::string(buffer, static_cast<std::size_t>(n)) : std::string();
  }

 private:
  std::string path_;
  int fd_ = -1;
  bool bound_ = false;
};

class SystemdNotify : public ::testing::Test {
 protected:
  void TearDown() override {
    unsetenv("NOTIFY_SOCKET");
    unsetenv("WATCHDOG_USEC");
    unsetenv("WATCHDOG_PID");
  }
};

TEST_F(SystemdNotify, IsANoOpOutsideSystemd) {
  unsetenv("NOTIFY_SOCKET");
  valved::SystemdNotifier n;
  EXPECT_FALSE(n.active());
  EXPECT_EQ(n.ready().kind, valved::NotifyResult::Kind::kNotUnderSystemd);
  EXPECT_TRUE(n.watchdog().ok());
  EXPECT_EQ(n.watchdog_interval().count(), 0);
  EXPECT_EQ(n.ready().describe(), "not under systemd");
}

TEST_F(SystemdNotify, SendsReadyStatusWatchdogAndStopping) {
  FakeSystemd systemd;
  ASSERT_TRUE(systemd.bound()) << std::strerror(errno);
  setenv("NOTIFY_SOCKET", systemd.path().c_str(), 1);
  valved::SystemdNotifier n;
  ASSERT_TRUE(n.active());
  EXPECT_EQ(n.ready().kind, valved::NotifyResult::Kind::kSent);
  EXPECT_EQ(systemd.receive(), "READY=1");
  EXPECT_EQ(n.status("aligning valve 2\nerr 3 mm").kind, valved::NotifyResult::Kind::kSent);
  EXPECT_EQ(systemd.receive(), "STATUS=aligning valve 2 err 3 mm");  // one assignment, not two
  EXPECT_EQ(n.watchdog().kind, valved::NotifyResult::Kind::kSent);
  EXPECT_EQ(systemd.receive(), "WATCHDOG=1");
  EXPECT_EQ(n.stopping().kind, valved::NotifyResult::Kind::kSent);
  EXPECT_EQ(systemd.receive(), "STOPPING=1");
}

TEST_F(SystemdNotify, WatchdogPingsOnlyWhileTheControlLoopAdvancesHealthily) {
  FakeSystemd systemd;
  ASSERT_TRUE(systemd.bound());
  setenv("NOTIFY_SOCKET", systemd.path().c_str(), 1);
  valved::SystemdNotifier n;
  using K = valved::NotifyResult::Kind;
  EXPECT_EQ(n.watchdog_if_alive(0, true).kind, K::kSkipped);  // no cycle yet
  EXPECT_EQ(n.watchdog_if_alive(50, true).kind, K::kSent);
  EXPECT_EQ(systemd.receive(), "WATCHDOG=1");
  EXPECT_EQ(n.watchdog_if_alive(50, true).kind, K::kSkipped);    // stalled: systemd must notice
  EXPECT_EQ(n.watchdog_if_alive(100, false).kind, K::kSkipped);  // running but faulted
  EXPECT_EQ(n.watchdog_if_alive(150, true).kind, K::kSent);
  EXPECT_EQ(systemd.receive(), "WATCHDOG=1");
  EXPECT_EQ(systemd.receive(false), "");  // the skipped ones sent nothing
}

TEST_F(SystemdNotify, ReadsTheWatchdogIntervalMeantForThisProcess) {
  setenv("WATCHDOG_USEC", "2000000", 1);
  setenv("WATCHDOG_PID", std::to_string(getpid()).c_str(), 1);
  EXPECT_EQ(valved::SystemdNotifier().watchdog_interval().count(), 2'000'000);
  setenv("WATCHDOG_PID", std::to_string(getpid() + 1).c_str(), 1);  // meant for another process
  EXPECT_EQ(valved::SystemdNotifier().watchdog_interval().count(), 0);
}

TEST_F(SystemdNotify, ReportsAnUnreachableSocketAsAnErrorValue) {
  const std::string missing = (fs::temp_directory_path() / "valved-no-such-socket").string();
  ::unlink(missing.c_str());
  setenv("NOTIFY_SOCKET", missing.c_str(), 1);
  valved::SystemdNotifier n;
  const valved::NotifyResult r = n.ready();
  EXPECT_EQ(r.kind, valved::NotifyResult::Kind::kError);
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.error, 0);
  EXPECT_EQ(r.describe().rfind("error: ", 0), 0u) << r.describe();
}

}  // namespace
