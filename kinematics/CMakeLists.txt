# valved::kinematics: the arm model, FK, Jacobian and the paper's DLS control law (sec. 5.2).
# Pure logic: no threads, no I/O. Every kinematics/src/*.cpp.
file(GLOB kinematics_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(kinematics_sources)
  add_library(valved_kinematics ${kinematics_sources})
  target_include_directories(valved_kinematics PUBLIC include)
  target_link_libraries(valved_kinematics PUBLIC Eigen3::Eigen)
else()
  add_library(valved_kinematics INTERFACE)
  target_include_directories(valved_kinematics INTERFACE include)
  target_link_libraries(valved_kinematics INTERFACE Eigen3::Eigen)
endif()
add_library(valved::kinematics ALIAS valved_kinematics)
