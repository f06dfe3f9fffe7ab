# The detector links core only (plus the imaging libraries): it runs on real photographs.
file(GLOB RINGSIM_DETECTOR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(ringsim_detector ${RINGSIM_DETECTOR_SOURCES})
target_link_libraries(ringsim_detector
  PUBLIC ringsim_core
  PRIVATE ringsim_warnings opencv_core opencv_imgproc opencv_calib3d
          opencv_aruco apriltag::apriltag Ceres::ceres)
