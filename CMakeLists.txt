cmake_minimum_required(VERSION 3.25)
project(valved VERSION 0.1.0 DESCRIPTION "Autonomous valve manipulation controller" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  # Timing measured in Debug builds lies; Release is the default.
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(VALVED_WERROR "Treat warnings as errors (on in CI)" OFF)
set(VALVED_SANITIZE "" CACHE STRING "Sanitizers: '', 'address,undefined' or 'thread'")
# Sanitizer builds leave the benchmarks out: timing under a sanitizer measures the sanitizer.
option(VALVED_BENCH "Build the benchmarks" ON)
# libFuzzer targets (tests/fuzz/, clang only). Every target is compiled with coverage
# instrumentation, so the one sanitizer build serves `make test-asan` and `make fuzz`.
option(VALVED_FUZZ "Build the libFuzzer targets (clang)" OFF)
# Sanitizer builds run slower: every test's ctest timeout is multiplied by this.
set(VALVED_TEST_TIMEOUT_SCALE 1 CACHE STRING "Multiplier of every test's timeout")

add_compile_options(-Wall -Wextra)
# GCC 12 reports false -Wrestrict positives on `"literal" + std::string` (GCC bug 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict)
endif()
if(VALVED_WERROR)
  add_compile_options(-Werror)
endif()
if(VALVED_SANITIZE)
  add_compile_options(-fsanitize=${VALVED_SANITIZE} -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=${VALVED_SANITIZE})
endif()
if(VALVED_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "VALVED_FUZZ needs clang (CC=clang CXX=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d videoio)
find_package(CycloneDDS REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(YAML REQUIRED IMPORTED_TARGET yaml-0.1)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
find_package(Threads REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(orocos_kdl REQUIRED)

# Modules in dependency order; each is a folder with its own CMakeLists.txt and one
# library target valved::<module>.
foreach(module rt kinematics vision sim fsm idl daemon)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

enable_testing()
add_subdirectory(tests)
if(VALVED_BENCH)
  add_subdirectory(bench)
endif()
