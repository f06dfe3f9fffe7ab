# The ringsim Python module: build/python/ringsim (the package, __init__.py) with the
# pybind11 extension _ringsim in it; use it with PYTHONPATH=build/python. The interpreter is
# Debian's (top-level CMakeLists.txt).
include(GNUInstallDirs)
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG REQUIRED)

set(RINGSIM_PYTHON_DIR ${PROJECT_BINARY_DIR}/python/ringsim)
pybind11_add_module(_ringsim MODULE ringsim_module.cc)
target_link_libraries(_ringsim PRIVATE
  ringsim_core ringsim_scene ringsim_render ringsim_detector ringsim_validate ringsim_export ringsim_warnings
  opencv_core opencv_imgcodecs)
target_compile_definitions(_ringsim PRIVATE RINGSIM_VERSION="${PROJECT_VERSION}")
set_target_properties(_ringsim PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${RINGSIM_PYTHON_DIR})
foreach(file __init__.py _ringsim.pyi py.typed)
  configure_file(ringsim/${file} ${RINGSIM_PYTHON_DIR}/${file} COPYONLY)
endforeach()
# In the build tree the data (camera presets) is the source tree's.
set(RINGSIM_PYTHON_DATA_DIR "")
set(RINGSIM_PYTHON_PRESETS_DIR "${PROJECT_SOURCE_DIR}/configs/cameras")
configure_file(ringsim/_paths.py.in ${RINGSIM_PYTHON_DIR}/_paths.py @ONLY)

# Installed: an importable `ringsim` package in the prefix's site-packages (Debian's python3
# finds it with PYTHONPATH=PREFIX/lib/python3.X/site-packages), whose _paths.py finds
# PREFIX/share/ringsim by a path relative to itself, so the prefix can be moved.
execute_process(
  COMMAND ${Python3_EXECUTABLE} -c
          "import sysconfig; print(sysconfig.get_path('platlib', 'posix_prefix', vars={'base': '.', 'platbase': '.'}))"
  OUTPUT_VARIABLE ringsim_site OUTPUT_STRIP_TRAILING_WHITESPACE)
string(REGEX REPLACE "^\\./" "" ringsim_site "${ringsim_site}")
set(RINGSIM_PYTHON_INSTALL_DIR "${ringsim_site}" CACHE STRING
    "Where cmake --install puts the ringsim Python package, relative to the prefix")
file(RELATIVE_PATH ringsim_package_to_data "/prefix/${RINGSIM_PYTHON_INSTALL_DIR}/ringsim"
     "/prefix/${CMAKE_INSTALL_DATADIR}/ringsim")
set(RINGSIM_PYTHON_DATA_DIR "relative:${ringsim_package_to_data}")
set(RINGSIM_PYTHON_PRESETS_DIR "")
configure_file(ringsim/_paths.py.in ${CMAKE_CURRENT_BINARY_DIR}/installed/_paths.py @ONLY)
install(TARGETS _ringsim LIBRARY DESTINATION ${RINGSIM_PYTHON_INSTALL_DIR}/ringsim)
install(FILES ringsim/__init__.py ringsim/_ringsim.pyi ringsim/py.typed ${CMAKE_CURRENT_BINARY_DIR}/installed/_paths.py
        DESTINATION ${RINGSIM_PYTHON_INSTALL_DIR}/ringsim)

if(RINGSIM_BUILD_TESTS)
  # pytest from ctest (label `python`): python/tests against the module in build/python.
  add_test(NAME python_module
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_module PROPERTIES LABELS python TIMEOUT 600
    ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;PYTHONPATH=${PROJECT_BINARY_DIR}/python;RINGSIM_SOURCE_DIR=${PROJECT_SOURCE_DIR};RINGSIM_BINARY=$<TARGET_FILE:ringsim>")
  if(RINGSIM_SANITIZE)
    # Debian's python3 is not instrumented: the sanitizer runtimes must be loaded first, and
    # the interpreter's own allocations at exit are not ours to report as leaks.
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                    OUTPUT_VARIABLE ringsim_libasan OUTPUT_STRIP_TRAILING_WHITESPACE)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libubsan.so
                    OUTPUT_VARIABLE ringsim_libubsan OUTPUT_STRIP_TRAILING_WHITESPACE)
    set_property(TEST python_module APPEND PROPERTY ENVIRONMENT
                 "LD_PRELOAD=${ringsim_libasan}:${ringsim_libubsan};ASAN_OPTIONS=detect_leaks=0")
  endif()
endif()
