# Benchmarks of vision. valved_add_bench() is defined in bench/CMakeLists.txt; the recorded
# approaches load etc/scenes/paper.yaml (valved::config valved::scene_loader, tests/sim).
if(NOT TARGET valved::vision OR NOT TARGET valved::sim)
  return()
endif()
valved_add_bench(NAME vision_bench SOURCES vision_bench.cpp LIBS valved::vision valved::sim valved::config valved::scene_loader)
target_include_directories(vision_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/vision)
