// DDS on loopback: command -> acknowledgement latency through DdsClient::send (what valvectl
// does) and status latency (dds_write on the daemon's DDS thread -> take here), against a
// daemon-side DdsEndpoint in a forked process; then ddsperf ping/pong in the same run, with the
// same loopback configuration, as the baseline.
//   bench_dds [--json=FILE] [--mode=full|quick]
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "bench_report.hpp"
#include "daemon/dds/dds_client.hpp"
#include "daemon/dds/dds_endpoint.hpp"

namespace {

constexpr const char* kLoopback = VALVED_SOURCE_DIR "/etc/cyclonedds-loopback.xml";

std::int64_t realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

valved::DdsConfig dds_config() {
  valved::DdsConfig c;
  c.config = kLoopback;
  c.robot_id = "bench";
  return c;
}

// The daemon side: the endpoint and a 200 Hz loop standing in for the control thread, until
// the parent closes the pipe.
[[noreturn]] void responder(int stop_fd) {
  valved::DdsEndpointOptions o;
  o.dds = dds_config();
  o.rules.valves = {"P1/V1"};
  valved::DdsEndpoint endpoint(o);
  std::atomic<bool> running{true};
  std::thread control([&] {
    valved::StatusSnapshot s;
    s.state.assign("HeadSearch");
    valved::Command c;
    while (running) {
      while (endpoint.pop_command(c)) {
      }
      s.stamp_ns = realtime_ns();
      ++s.timing.cycles;
      endpoint.offer_status(s);
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  char b;
  while (::read(stop_fd, &b, 1) > 0) {
  }
  running = false;
  control.join();
  std::_Exit(0);
}

struct Percentiles {
  double p50 = 0, p99 = 0, max = 0;
};

Percentiles summarize(const std::vector<double>& v) {
  return {bench::percentile(v, 0.5), bench::percentile(v, 0.99), bench::percentile(v, 1.0)};
}

// Runs ddsperf pong and ping for duration_s and returns ping's per-second medians and p99s [us].
bool run_ddsperf(int duration_s, std::vector<double>& p50s, std::vector<double>& p99s) {
  const std::string d = std::to_string(duration_s);
  const std::string pong = "ddsperf -D " + std::to_string(duration_s + 3) + " pong >/dev/null 2>&1 &";
  if (std::system(pong.c_str()) != 0) return false;
  std::FILE* p = ::popen(("ddsperf -D " + d + " ping size 256 2>&1").c_str(), "r");
  if (p == nullptr) return false;
  char line[1024];
  while (std::fgets(line, sizeof line, p) != nullptr) {
    const std::string l(line);
    const auto a = l.find(" 50% ");
    const auto b = l.find(" 99% ");
    if (a == std::string::npos || b == std::string::npos) continue;
    p50s.push_back(std::strtod(l.c_str() + a + 5, nullptr));
    p99s.push_back(std::strtod(l.c_str() + b + 5, nullptr));
  }
  ::pclose(p);
  return !p50s.empty();
}

}  // namespace

int main(int argc, char** argv) {
  const bench::Options options = bench::parse_options(argc, argv);
  // Never the default configuration: ddsperf and both participants use the loopback one.
  ::setenv("CYCLONEDDS_URI", (std::string("file://") + kLoopback).c_str(), 0);

  int pipe_fds[2];
  if (::pipe(pipe_fds) != 0) return 1;
  const pid_t child = ::fork();
  if (child == 0) {
    ::close(pipe_fds[1]);
    responder(pipe_fds[0]);
  }
  ::close(pipe_fds[0]);

  bench::Report report;
  int rc = 0;
  double ack_p50_us = 0;
  {
    valved::DdsClient client(dds_config());
    if (!client.status("bench", 20.0)) {
      std::fprintf(stderr, "bench_dds: the responder did not come up\n");
      rc = 1;
    } else {
      // Command -> acknowledgement, the whole DdsClient::send as valvectl uses it.
      const int n_ack = options.quick ? 300 : 3000;
      std::vector<double> ack_us;
      ack_us.reserve(static_cast<std::size_t>(n_ack));
      for (int i = 0; i < n_ack + 20; ++i) {
        valved::Command c;
        c.id = valved::DdsClient::new_command_id();
        c.kind = valved::CommandKind::kStop;
        const auto t0 = std::chrono::steady_clock::now();
        const auto r = client.send("bench", c, 5.0);
        const double us =
            std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
        if (r.outcome != valved::CommandOutcome::kAccepted) {
          std::fprintf(stderr, "bench_dds: command %d not accepted: %s\n", i, r.reason.c_str());
          rc = 1;
          break;
        }
        if (i >= 20) ack_us.push_back(us);  // the first ones include discovery
        std::this_thread::sleep_for(std::chrono::microseconds(500));
      }
      // Status: dds_write on the endpoint's thread (source timestamp) -> take here; and the
      // snapshot's age, which adds up to one publication period (50 Hz).
      valved::DdsParticipant participant(dds_config());
      valved::DdsTopic topic(participant, valved_msg_Status_desc, valved::kStatusTopic,
                             valved::DdsTopicKind::kStatus);
      valved::DdsReader<valved_msg_Status> reader(topic);
      const int n_status = options.quick ? 150 : 1500;
      std::vector<double> latency_us, age_us;
      int skipped = 0;
      while (static_cast<int>(latency_us.size()) < n_status && rc == 0) {
        if (!reader.wait(2.0)) {
          rc = 1;
          break;
        }
        const std::int64_t now = realtime_ns();
        reader.take([&](const valved_msg_Status& m, const dds_sample_info_t& info) {
          if (!info.valid_data) return;
          if (skipped++ < 2) return;  // the transient-local history
          latency_us.push_back(1e-3 * static_cast<double>(now - info.source_timestamp));
          age_us.push_back(1e-3 * static_cast<double>(now - m.stamp_ns));
        });
      }
      const Percentiles ack = summarize(ack_us);
      const Percentiles lat = summarize(latency_us);
      const Percentiles age = summarize(age_us);
      ack_p50_us = ack.p50;
      report.set("dds.ack_p50_us", ack.p50);
      report.set("dds.ack_p99_us", ack.p99);
      report.set("dds.ack_max_us", ack.max);
      report.set("dds.status_latency_p50_us", lat.p50);
      report.set("dds.status_latency_p99_us", lat.p99);
      report.set("dds.status_age_p99_us", age.p99);
      report.set("dds.ack_samples", static_cast<double>(ack_us.size()));
    }
  }
  ::close(pipe_fds[1]);
  int status = 0;
  ::waitpid(child, &status, 0);

  std::vector<double> p50s, p99s;
  if (run_ddsperf(options.quick ? 3 : 10, p50s, p99s)) {
    // ddsperf prints one-way latency (half its round trip) once a second; take the medians.
    const double p50 = bench::percentile(p50s, 0.5);
    report.set("dds.ddsperf_p50_us", p50);
    report.set("dds.ddsperf_p99_us", bench::percentile(p99s, 0.5));
    // Our round trip (command out, acknowledgement back) against ddsperf's (twice one-way).
    if (ack_p50_us > 0) report.set("dds.ack_p50_ratio_vs_ddsperf_rtt", ack_p50_us / (2.0 * p50));
  } else {
    std::fprintf(stderr, "bench_dds: ddsperf did not run (cyclonedds-tools installed?)\n");
    rc = 1;
  }
  if (!report.finish(options)) rc = 1;
  return rc;
}
