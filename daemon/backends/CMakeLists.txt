# valved::backend: the robot and camera interfaces a backend implements and the clock it stamps
# with (header-only). The backends themselves are one folder each.
add_library(valved_backend INTERFACE)
add_library(valved::backend ALIAS valved_backend)
target_include_directories(valved_backend INTERFACE include)
target_link_libraries(valved_backend INTERFACE valved::fsm valved::kinematics opencv_core)

add_subdirectory(sim)
add_subdirectory(camera)
add_subdirectory(dds)
