# One executable per *_test.cc; ctest sees every TEST as its own case.
find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

file(GLOB RINGSIM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(source ${RINGSIM_TEST_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source} test_util.cc)
  target_link_libraries(${name} PRIVATE
    ringsim_core ringsim_scene ringsim_render ringsim_detector ringsim_validate ringsim_calib
    ringsim_export ringsim_warnings GTest::gtest_main GTest::gmock
    opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d opencv_aruco opencv_objdetect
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
  # NO_PRETTY_VALUES: a parameterised test keeps its generated name (".../ring"), not its
  # parameter's bytes (`GetParam() = 264-byte object <D0-08 ...>`), in ctest's lines.
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES
                       PROPERTIES TIMEOUT 600 LABELS ${ringsim_test_labels})
endforeach()

# The installed library from another project: cmake --install, then find_package(ringsim)
# in tests/install_consumer (label `install`; about a minute, mostly the consumer's link).
add_test(NAME install_consumer
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/install_consumer
                 -DWORK_DIR=${PROJECT_BINARY_DIR}/install_consumer -DCCACHE=${RINGSIM_CCACHE}
                 -DROOT_DIR=${PROJECT_SOURCE_DIR} -DPYTHON=${Python3_EXECUTABLE}
                 -DPYTHON_SITE=${RINGSIM_PYTHON_INSTALL_DIR} -DVERSION=${PROJECT_VERSION}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer/run.cmake)
set_tests_properties(install_consumer PROPERTIES LABELS install TIMEOUT 600)

# docs/ci.md's CI job as a script (label `ci`, a few seconds): install, render, a user's
# detector (ringsim detect stands in), validate --detections, gate, and a seeded regression
# that must fail the gate.
add_test(NAME user_ci_job
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ci/user_ci_job.sh ${PROJECT_BINARY_DIR}
                 ${PROJECT_BINARY_DIR}/user_ci_job)
set_tests_properties(user_ci_job PROPERTIES LABELS ci TIMEOUT 300)

# The repository's Python tools (tests/tools: bench/compare_summaries.py), a second each.
if(Python3_EXECUTABLE)
  add_test(NAME python_tools
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tools)
  set_tests_properties(python_tools PROPERTIES LABELS unit TIMEOUT 120)
endif()

# report.html in a real browser (label `browser`): a small sweep, then headless Chromium's
# rendered DOM and a screenshot (tests/browser/check_report.py). Needs Debian's chromium
# (scripts/install_deps.sh); without it the test is not registered.
find_program(RINGSIM_CHROMIUM NAMES chromium chromium-browser)
if(RINGSIM_CHROMIUM AND Python3_EXECUTABLE)
  add_test(NAME report_browser
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/check_report.py
                   $<TARGET_FILE:ringsim> ${RINGSIM_CHROMIUM} ${PROJECT_SOURCE_DIR}
                   ${PROJECT_BINARY_DIR}/report_browser)
  set_tests_properties(report_browser PROPERTIES LABELS browser TIMEOUT 900)
  # Every published sweep report (docs/results) opens on its headline and first plot.
  add_test(NAME docs_reports_browser
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/check_docs_reports.py
                   ${RINGSIM_CHROMIUM} ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/docs_reports_browser)
  set_tests_properties(docs_reports_browser PROPERTIES LABELS browser TIMEOUT 900)
else()
  message(STATUS "chromium not found: the report_browser test (label browser) is left out")
endif()

# deploy/slurm_array.sh on a real one-node Slurm that the test starts and stops itself
# (label `cluster`, tests/cluster/slurm_array_test.sh). Needs root and Debian's slurm-wlm and
# munge (scripts/install_deps.sh); without them the test is not registered.
find_program(RINGSIM_SLURMCTLD slurmctld PATHS /usr/sbin)
find_program(RINGSIM_SLURMD slurmd PATHS /usr/sbin)
find_program(RINGSIM_MUNGED munged PATHS /usr/sbin)
find_program(RINGSIM_SBATCH sbatch)
if(RINGSIM_SLURMCTLD AND RINGSIM_SLURMD AND RINGSIM_MUNGED AND RINGSIM_SBATCH AND Python3_EXECUTABLE)
  add_test(NAME slurm_array
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cluster/slurm_array_test.sh $<TARGET_FILE:ringsim>
                   ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/slurm_array_test ${Python3_EXECUTABLE})
  set_tests_properties(slurm_array PROPERTIES LABELS cluster TIMEOUT 900)
else()
  message(STATUS "slurm-wlm / munge not found: the slurm_array test (label cluster) is left out")
endif()
