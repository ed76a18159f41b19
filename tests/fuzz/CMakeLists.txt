# libFuzzer harnesses, one per parser of outside input (tests/fuzz/README.md). Built only in a build configured
# with clang and -DVOLPERF_FUZZ=ON (tests/fuzz/fuzz.sh does that), where every module is compiled with
# AddressSanitizer, UndefinedBehaviorSanitizer and libFuzzer's coverage; `--target fuzzers` builds just the
# modules the harnesses link.
add_custom_target(fuzzers)
function(volperf_fuzzer name)
  cmake_parse_arguments(F "" "" "LIBS;SOURCES" ${ARGN})
  add_executable(fuzz_${name} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${name}.cpp ${F_SOURCES})
  set_target_properties(fuzz_${name} PROPERTIES UNITY_BUILD OFF)
  target_include_directories(fuzz_${name} PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(fuzz_${name} PRIVATE ${F_LIBS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzzers fuzz_${name})
endfunction()
volperf_fuzzer(qvis LIBS volperf_volume)
volperf_fuzzer(nrrd LIBS volperf_volume)
volperf_fuzzer(raw_options LIBS volperf_volume CLI11::CLI11 SOURCES ${CMAKE_SOURCE_DIR}/src/cli/raw_options.cpp)
volperf_fuzzer(import LIBS volperf_store)
volperf_fuzzer(transfer_function LIBS volperf_scene)
# The catalog parser alone: linking the plan module would compile all of it (and the model) for one file.
volperf_fuzzer(catalog LIBS volperf_core volperf_resources SOURCES ${CMAKE_SOURCE_DIR}/src/plan/catalog.cpp)
volperf_fuzzer(json LIBS volperf_scene)
volperf_fuzzer(brick_summary LIBS volperf_scene)
# The workload file parser alone (plan/workload_file.cpp), as the catalog's.
volperf_fuzzer(workload LIBS volperf_core SOURCES ${CMAKE_SOURCE_DIR}/src/plan/workload_file.cpp)
