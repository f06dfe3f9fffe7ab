# A project outside ringsim that uses an installed ringsim the way a user's project would:
# find_package, link the imported targets, include "core/...", "detector/...".
# DOC_PROGRAM: the C++ program of docs/cpp.md, extracted by run.cmake.
cmake_minimum_required(VERSION 3.22)
project(ringsim_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(ringsim 0.1 CONFIG REQUIRED)
add_executable(consumer consumer.cc)
target_link_libraries(consumer PRIVATE ringsim::ringsim_render ringsim::ringsim_detector
                                       ringsim::ringsim_validate)
if(DOC_PROGRAM)
  add_executable(render_detect_score ${DOC_PROGRAM})
  target_link_libraries(render_detect_score PRIVATE ringsim::ringsim_render ringsim::ringsim_detector
                                                    ringsim::ringsim_validate)
  target_compile_definitions(render_detect_score PRIVATE RINGSIM_DATA_DIR="${ringsim_DATA_DIR}")
endif()
