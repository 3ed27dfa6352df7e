# valved::config: etc/valved.yaml read into the parameter structs of the modules it configures
# (checked, with file, line and key in every error), the YAML reader, the robot model's loader
# and config -> fsm::CoreParams.
add_library(valved_config src/config.cpp src/config_reader.cpp src/core_params.cpp src/robot_loader.cpp
                          src/yaml_node.cpp)
add_library(valved::config ALIAS valved_config)
target_include_directories(valved_config PUBLIC include)
target_link_libraries(valved_config PUBLIC valved::fsm valved::kinematics valved::vision PRIVATE PkgConfig::YAML)

add_subdirectory(scene)
