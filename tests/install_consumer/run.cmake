# ctest's install_consumer test: an installed ringsim that stands alone.
#  1. cmake --install the build into a fresh prefix, then move the prefix elsewhere (nothing
#     may depend on where it was installed);
#  2. configure and build tests/install_consumer against it with find_package(ringsim):
#     consumer.cc and the program of docs/cpp.md;
#  3. run standalone.sh with the source tree out of the way (a private mount namespace with
#     an empty tmpfs over it, when unshare allows; otherwise the check that no installed text
#     file names the source tree has to do): ringsim --version, a scene with a camera preset
#     rendered by the installed binary, the docs/cpp.md program on it, and the installed
#     Python package imported and run from the prefix alone.
# -D BUILD_DIR (the ringsim build), SOURCE_DIR (tests/install_consumer), WORK_DIR (scratch),
#    ROOT_DIR (the source tree), CCACHE, PYTHON (interpreter), PYTHON_SITE (the package's
#    folder relative to the prefix, "" without the Python module), VERSION.
file(REMOVE_RECURSE ${WORK_DIR})
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    string(REPLACE ";" " " line "${ARGN}")
    message(FATAL_ERROR "failed (${rc}): ${line}")
  endif()
endfunction()
run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK_DIR}/installed)
# Step 1. The prefix moves outside the source tree (WORK_DIR is inside the build, inside it).
string(RANDOM LENGTH 8 tag)
set(moved /tmp/ringsim_install_test_${tag})
file(REMOVE_RECURSE ${moved})
file(MAKE_DIRECTORY ${moved})
run(cp -a ${WORK_DIR}/installed ${moved}/prefix)
file(REMOVE_RECURSE ${WORK_DIR}/installed)
set(prefix ${moved}/prefix)
# No installed text file may name the source tree (a path baked in at build time).
file(GLOB_RECURSE installed_text ${prefix}/share/* ${prefix}/lib/cmake/* ${prefix}/*.py)
foreach(f ${installed_text})
  file(READ ${f} text)
  string(FIND "${text}" "${ROOT_DIR}" at)
  if(NOT at EQUAL -1)
    message(FATAL_ERROR "${f} names the source tree ${ROOT_DIR}")
  endif()
endforeach()
# Step 2. Only the install prefix, so a ringsim found elsewhere (the build tree) cannot stand in.
file(READ ${ROOT_DIR}/docs/cpp.md cpp_md)
string(REGEX MATCH "```cpp\n(.*)```" block "${cpp_md}")
string(REGEX REPLACE "^```cpp\n" "" program "${block}")
string(REGEX REPLACE "```$" "" program "${program}")
file(WRITE ${moved}/render_detect_score.cc "${program}")
set(launcher)
if(CCACHE)
  set(launcher -DCMAKE_CXX_COMPILER_LAUNCHER=${CCACHE})
endif()
run(${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${moved}/build -G Ninja -DCMAKE_BUILD_TYPE=Release
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
    -DDOC_PROGRAM=${moved}/render_detect_score.cc ${launcher})
run(${CMAKE_COMMAND} --build ${moved}/build)
run(${moved}/build/consumer)
# Step 3. The installed tool, program and package with the source tree hidden.
set(script ${SOURCE_DIR}/standalone.sh)
set(args ${prefix} ${moved} "${PYTHON}" "${PYTHON_SITE}" ${VERSION})
execute_process(COMMAND unshare --mount --propagation private true RESULT_VARIABLE can_unshare
                OUTPUT_QUIET ERROR_QUIET)
# The script is read before the source tree is hidden: bash is given its text.
file(READ ${script} script_text)
file(WRITE ${moved}/standalone.sh "${script_text}")
if(can_unshare EQUAL 0)
  run(unshare --mount --propagation private sh -c
      "mount -t tmpfs tmpfs '${ROOT_DIR}' && exec bash '${moved}/standalone.sh' \"$@\"" sh ${args} ${ROOT_DIR})
else()
  message(STATUS "unshare --mount is not allowed here: running with the source tree in place")
  run(bash ${moved}/standalone.sh ${args} "")
endif()
file(REMOVE_RECURSE ${moved})
