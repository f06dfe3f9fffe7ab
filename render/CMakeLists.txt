file(GLOB RINGSIM_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(ringsim_render ${RINGSIM_RENDER_SOURCES})
target_link_libraries(ringsim_render
  PUBLIC ringsim_core ringsim_scene
  PRIVATE ringsim_warnings embree PNG::PNG JPEG::JPEG OpenEXR::OpenEXR Threads::Threads opencv_core
          opencv_imgproc)
