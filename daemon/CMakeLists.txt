# valved::daemon: configuration (and the loaders of the robot model and scenes), backends and
# the two drivers of the control core. Every daemon/src/*.cpp but the executables' mains.
file(GLOB daemon_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(FILTER daemon_sources EXCLUDE REGEX ".*/src/main\\.cpp$")
# A developer may leave work-in-progress sources out of a private build (regex on the path).
set(VALVED_DAEMON_EXCLUDE "" CACHE STRING "Regex of daemon/src files to leave out (development only)")
if(VALVED_DAEMON_EXCLUDE)
  list(FILTER daemon_sources EXCLUDE REGEX "${VALVED_DAEMON_EXCLUDE}")
endif()
add_library(valved_daemon ${daemon_sources})
add_library(valved::daemon ALIAS valved_daemon)
target_include_directories(valved_daemon PUBLIC include)
target_link_libraries(valved_daemon PUBLIC Eigen3::Eigen Threads::Threads PkgConfig::SYSTEMD PRIVATE PkgConfig::YAML)
# The daemon wires every module; it is configured last, so the ones that exist are known here.
foreach(module rt kinematics vision sim fsm idl)
  if(TARGET valved::${module})
    target_link_libraries(valved_daemon PUBLIC valved::${module})
  endif()
endforeach()

# The daemon's OpenCV camera backend (videoio) and its annotated demo frames (imgcodecs).
target_link_libraries(valved_daemon PUBLIC opencv_videoio opencv_imgcodecs)

add_executable(valved src/main.cpp)
target_link_libraries(valved PRIVATE valved::daemon)

add_subdirectory(tools)
