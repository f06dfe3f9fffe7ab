# Matching, error statistics, sweeps, reports and plots. Links every other layer (DESIGN §1).
file(GLOB RINGSIM_VALIDATE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(ringsim_validate ${RINGSIM_VALIDATE_SOURCES})
target_link_libraries(ringsim_validate
  PUBLIC ringsim_core ringsim_scene ringsim_render ringsim_detector
  PRIVATE ringsim_warnings ringsim_calib Threads::Threads opencv_core opencv_imgproc)
