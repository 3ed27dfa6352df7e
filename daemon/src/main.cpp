// valved: the valve-manipulation controller daemon.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "daemon/config.hpp"
#include "daemon/config_error.hpp"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitUsage = 2;

void usage(std::FILE* to) {
  std::fprintf(to,
               "usage: valved [--config FILE]\n"
               "       valved --check-config FILE   validate FILE and print the effective configuration\n");
}

}  // namespace

int main(int argc, char** argv) {
  std::string config_path = "etc/valved.yaml";
  bool check_only = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--check-config" || a == "--config") && i + 1 < argc) {
      check_only = check_only || a == "--check-config";
      config_path = argv[++i];
    } else if (a == "--help" || a == "-h") {
      usage(stdout);
      return kExitOk;
    } else {
      std::fprintf(stderr, "valved: unknown argument '%s'\n", a.c_str());
      usage(stderr);
      return kExitUsage;
    }
  }
  try {
    const valved::Config config = valved::load_config(config_path);
    if (check_only) {
      std::fputs(valved::to_yaml(config).c_str(), stdout);
      return kExitOk;
    }
    std::fprintf(stderr, "valved: the control daemon is not built yet; use --check-config\n");
    return kExitUsage;
  } catch (const valved::ConfigError& e) {
    std::fprintf(stderr, "valved: %s\n", e.what());
    return kExitUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "valved: %s\n", e.what());
    return 1;
  }
}
