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
option(RINGSIM_BUILD_PYTHON "Build the Python module into build/python/ringsim" ON)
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

# The whole suite under AddressSanitizer and UndefinedBehaviorSanitizer with Debian's GCC
# (scripts/sanitize.sh builds build-asan/ and runs every test in it). -O1 keeps the build and
# the run short enough for one machine; the fuzz build above is the clang counterpart.
option(RINGSIM_SANITIZE "Build libraries, tools and tests with ASan and UBSan (GCC, -O1)" OFF)
if(RINGSIM_SANITIZE)
  if(RINGSIM_FUZZ)
    message(FATAL_ERROR "RINGSIM_SANITIZE and RINGSIM_FUZZ are separate builds; choose one")
  endif()
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g1 -O1)
  add_link_options(-fsanitize=address,undefined)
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
find_package(JPEG REQUIRED)  # render/image_codec.cc: libjpeg directly, not OpenCV imgcodecs (start-up cost)
find_package(embree 3 CONFIG REQUIRED)
# Debian's Imath config (through OpenEXR's) reports a PyImath library that only the
# python3-imath package brings, and Ceres's looks for an optional METIS: about 30 status
# lines a configure that ask nothing of a user. Their status lines are hidden (warnings and
# errors still show); cmake --log-level=STATUS brings them back.
if(NOT CMAKE_MESSAGE_LOG_LEVEL)
  set(ringsim_quiet_dependencies ON)
  set(CMAKE_MESSAGE_LOG_LEVEL NOTICE)
endif()
find_package(OpenEXR CONFIG REQUIRED)
find_package(OpenCV 4 CONFIG REQUIRED COMPONENTS core imgproc imgcodecs calib3d aruco objdetect)
find_package(apriltag CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(Ceres CONFIG REQUIRED)
if(ringsim_quiet_dependencies)
  unset(CMAKE_MESSAGE_LOG_LEVEL)
endif()
find_package(TinyGLTF CONFIG REQUIRED)

enable_testing()

add_subdirectory(core)
add_subdirectory(scene)
add_subdirectory(render)
add_subdirectory(detector)
add_subdirectory(calib)
add_subdirectory(validate)
add_subdirectory(export)
# The libraries go into shared objects (the Python module, a user's own shared library), so
# they are position independent; executables stay as they are.
set_target_properties(ringsim_core ringsim_scene ringsim_render ringsim_detector ringsim_calib
                      ringsim_validate ringsim_export PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_subdirectory(fuzz)
# The fuzz build (RINGSIM_FUZZ) has the libraries and harnesses only: no tool, module or install.
if(NOT RINGSIM_FUZZ)
add_subdirectory(tools)
target_compile_definitions(ringsim PRIVATE RINGSIM_VERSION="${PROJECT_VERSION}")  # ringsim --version
# Debian's interpreter: Debian's pybind11, numpy, pytest and cv2 belong to it (a python3
# earlier on PATH, e.g. pyenv's, has none of them). The Python module and the Python-driven
# tests use it.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
if(RINGSIM_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# `cmake --install build --prefix P` installs the libraries, their headers (P/include/ringsim,
# included as "core/camera.h"), the ringsim tool and ringsimConfig.cmake, so another project
# can find_package(ringsim) (tests/install_consumer builds one against such an install).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(RINGSIM_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/ringsim)
# ringsim_warnings is exported only because static libraries carry their private links
# ($<LINK_ONLY:...>); it adds no flags to a consumer.
install(TARGETS ringsim_warnings ringsim_core ringsim_scene ringsim_render ringsim_detector
                ringsim_calib ringsim_validate ringsim_export
        EXPORT ringsimTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ringsim)
install(TARGETS ringsim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(dir core scene render detector calib validate export)
  install(DIRECTORY ${dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ringsim/${dir}
          FILES_MATCHING PATTERN "*.h")
endforeach()
install(EXPORT ringsimTargets NAMESPACE ringsim:: DESTINATION ${RINGSIM_INSTALL_CMAKEDIR})
# The data a user's scenes and experiments refer to: PREFIX/share/ringsim/configs (camera
# presets, detector configs, example experiments and scenes, arms, trajectories, lab) and
# assets/ (the lab's glTF), in the source tree's layout so that their relative paths hold.
# An installed ringsim finds its presets there (core/camera_io.h InstalledDataDir).
set(RINGSIM_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/ringsim)
install(DIRECTORY configs DESTINATION ${RINGSIM_INSTALL_DATADIR})
install(DIRECTORY assets DESTINATION ${RINGSIM_INSTALL_DATADIR} PATTERN "*.py" EXCLUDE)
configure_package_config_file(cmake/ringsimConfig.cmake.in
  ${PROJECT_BINARY_DIR}/ringsimConfig.cmake INSTALL_DESTINATION ${RINGSIM_INSTALL_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/ringsimConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/ringsimConfig.cmake
              ${PROJECT_BINARY_DIR}/ringsimConfigVersion.cmake
        DESTINATION ${RINGSIM_INSTALL_CMAKEDIR})
endif()
if(RINGSIM_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(RINGSIM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
