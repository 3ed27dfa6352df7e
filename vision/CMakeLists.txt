# valved::vision: LED detection (the paper's four steps and a fast path), coplanar pose, the
# valve angles of eqs. (1)-(3) and the estimate filter of sec. 4. Pure logic: no threads, no I/O.
file(GLOB vision_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(valved_vision ${vision_sources})
add_library(valved::vision ALIAS valved_vision)
target_include_directories(valved_vision PUBLIC include PRIVATE src)
target_link_libraries(valved_vision PUBLIC Eigen3::Eigen opencv_core opencv_imgproc opencv_calib3d)
