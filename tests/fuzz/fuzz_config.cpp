// The config reader (daemon/config: libyaml -> YamlNode -> ConfigReader -> Config) on any bytes:
// a Config, or a ConfigError naming the file; nothing else may leave load_config().
#include <cstddef>
#include <cstdint>
#include <string>

#include "daemon/config/config.hpp"
#include "daemon/config/config_error.hpp"
#include "daemon/config/core_params.hpp"
#include "fuzz_input.hpp"
#include "fuzz_scratch.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::scratch_file("valved.yaml", data, size);
  try {
    const valved::Config config = valved::load_config(path);
    (void)valved::to_core_params(config);
    FUZZ_CHECK(!valved::to_yaml(config).empty());
    FUZZ_CHECK(!valved::config_values(config).empty());
  } catch (const valved::ConfigError& e) {
    FUZZ_CHECK(e.file() == path);
  }
  return 0;
}
