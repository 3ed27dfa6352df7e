# valved::daemon: configuration, backends and the two drivers of the control core.
add_library(valved_daemon
  src/yaml_node.cpp
  src/config_reader.cpp
  src/config.cpp
)
add_library(valved::daemon ALIAS valved_daemon)
target_include_directories(valved_daemon PUBLIC include)
target_link_libraries(valved_daemon PUBLIC Eigen3::Eigen PRIVATE PkgConfig::YAML)

add_executable(valved src/main.cpp)
target_link_libraries(valved PRIVATE valved::daemon)
