file(GLOB RINGSIM_SCENE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(ringsim_scene ${RINGSIM_SCENE_SOURCES})
target_link_libraries(ringsim_scene
  PUBLIC ringsim_core
  PRIVATE ringsim_warnings apriltag::apriltag opencv_core opencv_aruco Ceres::ceres
          TinyGLTF::TinyGLTF PNG::PNG JPEG::JPEG)
