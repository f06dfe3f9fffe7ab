# One executable per *_test.cc; ctest sees every TEST as its own case.
find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

file(GLOB RINGSIM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(source ${RINGSIM_TEST_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source} test_util.cc)
  target_link_libraries(${name} PRIVATE
    ringsim_core ringsim_scene ringsim_render ringsim_detector ringsim_validate ringsim_calib
    ringsim_warnings GTest::gtest_main GTest::gmock
    opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d opencv_aruco
    apriltag::apriltag Threads::Threads)
  target_compile_definitions(${name} PRIVATE
    RINGSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    RINGSIM_BINARY="$<TARGET_FILE:ringsim>")
  # Only the tests that run the command line wait for the ringsim binary, so a broken tool
  # file does not block every other test from building. (Read at configure time: a test that
  # starts calling RunRingsim needs a re-run of cmake to gain the dependency; `all` builds
  # ringsim anyway.)
  file(READ ${source} test_text)
  if(test_text MATCHES "RunRingsim")
    add_dependencies(${name} ringsim)
  endif()
  set(ringsim_test_labels unit)
  if(name MATCHES "^accuracy_")
    set(ringsim_test_labels accuracy)  # ctest -L accuracy: seeded sweeps against tests/accuracy_floors.yaml
  endif()
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 600 LABELS ${ringsim_test_labels})
endforeach()
