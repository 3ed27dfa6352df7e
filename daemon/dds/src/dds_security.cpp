#include "daemon/dds/dds_security.hpp"

#include <array>
#include <filesystem>
#include <vector>

#include <dlfcn.h>

namespace valved {
namespace {

namespace fs = std::filesystem;

struct Plugin {
  const char* prefix;  // "dds.sec.<prefix>.library.*"
  const char* file;
  const char* init;
  const char* finalize;
};

constexpr std::array<Plugin, 3> kPlugins{{
    {"auth", "libdds_security_auth.so", "init_authentication", "finalize_authentication"},
    {"access", "libdds_security_ac.so", "init_access_control", "finalize_access_control"},
    {"crypto", "libdds_security_crypto.so", "init_crypto", "finalize_crypto"},
}};

bool has_plugins(const fs::path& dir) {
  std::error_code ec;
  for (const Plugin& p : kPlugins) {
    if (!fs::is_regular_file(dir / p.file, ec)) return false;
  }
  return true;
}

// Where libddsc was loaded from: the plugins must be the same build as the library.
fs::path ddsc_dir() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&dds_create_participant), &info) == 0 || info.dli_fname == nullptr) {
    return {};
  }
  std::error_code ec;
  const fs::path lib = fs::canonical(info.dli_fname, ec);
  return ec ? fs::path(info.dli_fname).parent_path() : lib.parent_path();
}

std::string file_uri(const std::string& path) {
  std::error_code ec;
  const fs::path p = fs::absolute(path, ec);
  return "file:" + (ec ? path : p.lexically_normal().string());
}

}  // namespace

std::string dds_security_plugin_dir(const DdsSecurityConfig& config) {
  std::vector<fs::path> candidates;
  if (!config.plugin_dir.empty()) {
    candidates.emplace_back(config.plugin_dir);
  } else if (const fs::path dir = ddsc_dir(); !dir.empty()) {
    // Debian's libddsc0debian keeps them in a private folder, off the loader's search path.
    candidates = {dir, dir / "libddsc0debian"};
  }
  std::string looked;
  for (const fs::path& dir : candidates) {
    if (has_plugins(dir)) return fs::absolute(dir).lexically_normal().string();
    looked += (looked.empty() ? "" : ", ") + dir.string();
  }
  throw DdsSecurityError(
      "DDS Security: Cyclone's security plugins (libdds_security_auth.so, _ac.so, "
      "_crypto.so) are not in " +
          (looked.empty() ? std::string("any folder (libddsc not located)") : looked) +
          "; install Debian's libddsc0debian or set dds.security.plugin_dir",
      DDS_RETCODE_PRECONDITION_NOT_MET);
}

void apply_dds_security(dds_qos_t* qos, const DdsSecurityConfig& config) {
  const fs::path dir = dds_security_plugin_dir(config);
  for (const Plugin& p : kPlugins) {
    const std::string key = std::string("dds.sec.") + p.prefix + ".library.";
    dds_qset_prop(qos, (key + "path").c_str(), (dir / p.file).c_str());
    dds_qset_prop(qos, (key + "init").c_str(), p.init);
    dds_qset_prop(qos, (key + "finalize").c_str(), p.finalize);
  }
  dds_qset_prop(qos, "dds.sec.auth.identity_ca", file_uri(config.identity_ca).c_str());
  dds_qset_prop(qos, "dds.sec.auth.identity_certificate", file_uri(config.identity_certificate).c_str());
  dds_qset_prop(qos, "dds.sec.auth.private_key", file_uri(config.private_key).c_str());
  dds_qset_prop(qos, "dds.sec.access.permissions_ca", file_uri(config.permissions_ca).c_str());
  dds_qset_prop(qos, "dds.sec.access.governance", file_uri(config.governance).c_str());
  dds_qset_prop(qos, "dds.sec.access.permissions", file_uri(config.permissions).c_str());
}

}  // namespace valved
