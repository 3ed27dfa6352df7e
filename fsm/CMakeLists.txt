# valved::fsm: the operating procedure of sec. 4 and the control core that drives it.
# Pure logic: no threads, no clock, no I/O.
file(GLOB fsm_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/steps/*.cpp)
add_library(valved_fsm ${fsm_sources})
add_library(valved::fsm ALIAS valved_fsm)
target_include_directories(valved_fsm PUBLIC include PRIVATE src)
target_link_libraries(valved_fsm PUBLIC valved::kinematics valved::camera Eigen3::Eigen)
