file(GLOB RINGSIM_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(ringsim ${RINGSIM_TOOL_SOURCES})
target_link_libraries(ringsim PRIVATE
  ringsim_core ringsim_scene ringsim_render ringsim_detector ringsim_validate ringsim_export ringsim_calib
  ringsim_warnings CLI11::CLI11 opencv_core opencv_imgproc opencv_aruco
  apriltag::apriltag)
# Users expect build/ringsim (DESIGN §6).
set_target_properties(ringsim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
