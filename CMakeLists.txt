cmake_minimum_required(VERSION 3.22)
project(ringsim VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# ccache, when installed, shares compiled objects between build folders.
find_program(RINGSIM_CCACHE ccache)
if(RINGSIM_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${RINGSIM_CCACHE})
  set(CMAKE_C_COMPILER_LAUNCHER ${RINGSIM_CCACHE})
endif()

option(RINGSIM_WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)
# No -march=native: GCC 12 with it has miscompiled small Eigen code on these machines.
option(RINGSIM_AVX2 "Compile with -mavx2 -mfma" OFF)
option(RINGSIM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(RINGSIM_BUILD_BENCH "Build the benchmarks in bench/" ON)
# A clang build of the libraries and the libFuzzer harnesses only (fuzz/README.md):
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DRINGSIM_FUZZ=ON
option(RINGSIM_FUZZ "Build fuzz/ with libFuzzer, ASan and UBSan (clang); no tools, tests or benchmarks" OFF)
if(RINGSIM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "RINGSIM_FUZZ needs clang (CC=clang CXX=clang++)")
  endif()
  # Coverage for libFuzzer and both sanitizers on every ringsim object; -O1 keeps ASan's
  # reports readable and the build short.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g -O1)
  add_link_options(-fsanitize=address,undefined)
  set(RINGSIM_BUILD_TESTS OFF)
  set(RINGSIM_BUILD_BENCH OFF)
endif()

# One INTERFACE target carries the warning flags; every ringsim target links it.
add_library(ringsim_warnings INTERFACE)
target_compile_options(ringsim_warnings INTERFACE -Wall -Wextra -Wno-unused-parameter)
if(RINGSIM_WERROR)
  target_compile_options(ringsim_warnings INTERFACE -Werror)
endif()
if(RINGSIM_AVX2)
  target_compile_options(ringsim_warnings INTERFACE -mavx2 -mfma)
endif()

find_package(Threads REQUIRED)
find_package(Eigen3 3.4 CONFIG REQUIRED)
find_package(yaml-cpp CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(PNG REQUIRED)
find_package(embree 3 CONFIG REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
find_package(OpenCV 4 CONFIG REQUIRED COMPONENTS core imgproc imgcodecs calib3d aruco)
find_package(apriltag CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(Ceres CONFIG REQUIRED)
find_package(TinyGLTF CONFIG REQUIRED)

enable_testing()

add_subdirectory(core)
add_subdirectory(scene)
add_subdirectory(render)
add_subdirectory(detector)
add_subdirectory(validate)
if(NOT RINGSIM_FUZZ)
  add_subdirectory(tools)
endif()
add_subdirectory(fuzz)
if(RINGSIM_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(RINGSIM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
