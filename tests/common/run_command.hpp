#pragma once
// Tests that drive the real binaries (valvectl, openssl, probes) through a shell.

#include <array>
#include <cstdio>
#include <string>

#include <sys/wait.h>

namespace testing_support {

struct ProcessResult {
  int exit_code = -1;  ///< the command's exit status; -1 when it did not exit normally
  std::string output;  ///< stdout and stderr together
};

/// Runs a shell command line and returns its exit status and everything it printed.
inline ProcessResult run_command(const std::string& command) {
  ProcessResult r;
  std::FILE* p = ::popen((command + " 2>&1").c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf;
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int status = ::pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace testing_support
