add_library(ringsim_core
  camera.cc
  camera_io.cc
  config.cc
  error.cc
  file_io.cc
  image_header.cc
  json_io.cc
  marker_geometry.cc
  rigid3d.cc
  rng.cc
)
target_include_directories(ringsim_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ringsim_core
  PUBLIC Eigen3::Eigen yaml-cpp nlohmann_json::nlohmann_json
  PRIVATE ringsim_warnings)
