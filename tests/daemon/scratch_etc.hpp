#pragma once
// A scratch copy of etc/ for one test, so that an edited or an extra valved.yaml in it still finds
// the robot model, scenes and DDS configuration by their relative paths.

#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>

namespace daemon_test {

/// Creates (afresh) a temporary directory named after `tag`, the process and the running test,
/// with a copy of the source tree's etc/ in it; the caller removes it.
inline std::filesystem::path scratch_etc(const std::string& tag) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / (tag + "-" + std::to_string(::getpid()) + "-" +
                                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::remove_all(dir);
  fs::create_directories(dir);
  fs::copy(fs::path(VALVED_SOURCE_DIR) / "etc", dir, fs::copy_options::recursive);
  return dir;
}

}  // namespace daemon_test
