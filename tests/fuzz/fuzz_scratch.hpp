#pragma once
/// A scratch folder for the YAML fuzz targets: each input is written to a file there, beside
/// links to etc/robot, etc/scenes, the loopback Cyclone configuration and the shipped scenes, so
/// the relative paths the shipped files use resolve and the loaders get past their file checks.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include <unistd.h>

namespace fuzz {

inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    namespace fs = std::filesystem;
    const fs::path etc = fs::path(VALVED_SOURCE_DIR) / "etc";
    const fs::path d = fs::temp_directory_path() / ("valved-fuzz-" + std::to_string(::getpid()));
    fs::create_directories(d / "families");
    std::error_code ec;
    fs::create_directory_symlink(etc / "robot", d / "robot", ec);
    fs::create_directory_symlink(etc / "scenes", d / "scenes", ec);
    fs::create_symlink(etc / "cyclonedds-loopback.xml", d / "cyclonedds-loopback.xml", ec);
    // A family names its base scene relative to itself ("../paper.yaml").
    for (const char* s : {"paper.yaml", "harsh.yaml"}) fs::create_symlink(etc / "scenes" / s, d / s, ec);
    return d;
  }();
  static const bool cleanup = [] {
    // Registered after dir is made, so it runs before dir is destroyed.
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(scratch_dir(), ec);
    });
    return true;
  }();
  (void)cleanup;
  return dir;
}

/// Writes data to scratch_dir()/name and returns its path.
inline std::string scratch_file(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const std::string path = (scratch_dir() / name).string();
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

}  // namespace fuzz
