# The camera model fitted to photographs (`ringsim camera fit`) and digital twins of them
# (`ringsim twin`): measurements of board images, the fit, the twin report.
file(GLOB RINGSIM_CALIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(ringsim_calib ${RINGSIM_CALIB_SOURCES})
target_link_libraries(ringsim_calib
  PUBLIC ringsim_core ringsim_scene ringsim_render ringsim_detector
  PRIVATE ringsim_warnings opencv_core opencv_calib3d Ceres::ceres)
