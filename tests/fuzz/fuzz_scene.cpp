// The scene loader (daemon/config/scene) on any bytes, as a scene and as a scene family: a
// scene, or a ConfigError naming the file; nothing else may leave the loaders.
#include <cstddef>
#include <cstdint>
#include <string>

#include "daemon/config/config_error.hpp"
#include "daemon/config/robot_loader.hpp"
#include "daemon/config/scene/family_loader.hpp"
#include "daemon/config/scene/scene_loader.hpp"
#include "fuzz_input.hpp"
#include "fuzz_scratch.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const kinematics::RobotDescription robot =
      valved::load_robot_description(std::string(VALVED_SOURCE_DIR) + "/etc/robot/baxter.yaml");
  const std::string scene_path = fuzz::scratch_file("scene.yaml", data, size);
  try {
    const sim::Scene scene = valved::load_scene(scene_path, robot);
    (void)scene;
  } catch (const valved::ConfigError& e) {
    FUZZ_CHECK(e.file() == scene_path);
  }
  // A family's base scene is relative to it: families/x.yaml names ../paper.yaml.
  const std::string family_path = fuzz::scratch_file("families/family.yaml", data, size);
  try {
    (void)valved::load_family(family_path, robot);
  } catch (const valved::ConfigError&) {
    // Its own file's error or its base scene's: both name a file.
  }
  return 0;
}
