# Fuzz harnesses (fuzz/README.md). Each fuzz_<name>.cc defines LLVMFuzzerTestOneInput
# and has its seed corpus in tests/fuzz/<name>/ (crash inputs found later go there too).
#  - RINGSIM_FUZZ=ON (clang, a build folder of its own): linked with libFuzzer, ASan and UBSan;
#    ctest -L fuzz runs each for a bounded number of executions from its seeds.
#  - Otherwise (the GCC build): linked with replay_main.cc; ctest -L fuzz runs each once on
#    every seed, so the corpora and saved crash inputs are regression tests in every build.
add_library(ringsim_fuzz_util STATIC fuzz_util.cc)
target_link_libraries(ringsim_fuzz_util PUBLIC ringsim_core PRIVATE ringsim_warnings)
target_compile_definitions(ringsim_fuzz_util PRIVATE RINGSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# name, executions per ctest run (sized so that the whole label takes a few minutes on 2 cores
# under ASan; the per-input -timeout catches hangs without timing anything).
set(RINGSIM_FUZZ_HARNESSES
  scene_yaml 6000
  experiment_yaml 1500
  detector_config 2000
  camera_file 10000
  gltf 6000
  image_decode 6000
  detectors_image 1500
  frames_csv 6000
  sweep_files 6000
  detector_run 1500)
list(LENGTH RINGSIM_FUZZ_HARNESSES n)
math(EXPR last "${n} - 1")
foreach(i RANGE 0 ${last} 2)
  math(EXPR j "${i} + 1")
  list(GET RINGSIM_FUZZ_HARNESSES ${i} name)
  list(GET RINGSIM_FUZZ_HARNESSES ${j} runs)
  set(target fuzz_${name})
  set(seeds ${PROJECT_SOURCE_DIR}/tests/fuzz/${name})
  add_executable(${target} ${target}.cc)
  target_link_libraries(${target} PRIVATE ringsim_fuzz_util ringsim_core ringsim_scene
                        ringsim_detector ringsim_validate ringsim_warnings)
  if(RINGSIM_FUZZ)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
    # New inputs go to the build folder, never into the seeds.
    set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus_${name})
    file(MAKE_DIRECTORY ${work})
    add_test(NAME ${target}
             COMMAND ${target} -runs=${runs} -seed=1 -timeout=120 -rss_limit_mb=4096
                     -max_len=65536 -print_final_stats=1 ${work} ${seeds})
  else()
    target_sources(${target} PRIVATE replay_main.cc)
    add_test(NAME ${target}_replay COMMAND ${target} ${seeds})
    set(target ${target}_replay)
  endif()
  set_tests_properties(${target} PROPERTIES LABELS fuzz TIMEOUT 900
                       ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
endforeach()
