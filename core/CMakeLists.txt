add_library(ringsim_core
  camera.cc
  camera_io.cc
  config.cc
  error.cc
  file_io.cc
  image_header.cc
  input_budget.cc
  json_io.cc
  json_reader.cc
  marker_geometry.cc
  rigid3d.cc
  rng.cc
)
# Headers are included as "core/camera.h": the source root in the build, include/ringsim
# once installed.
target_include_directories(ringsim_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                               $<INSTALL_INTERFACE:include/ringsim>)
target_link_libraries(ringsim_core
  PUBLIC Eigen3::Eigen yaml-cpp nlohmann_json::nlohmann_json
  PRIVATE ringsim_warnings)
