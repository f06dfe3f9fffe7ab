# BOP and COCO datasets from a labelled ringsim dataset (labels + PNG + EXR).
file(GLOB RINGSIM_EXPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(ringsim_export ${RINGSIM_EXPORT_SOURCES})
target_link_libraries(ringsim_export
  PUBLIC ringsim_core ringsim_validate
  PRIVATE ringsim_warnings ringsim_render ringsim_scene)
