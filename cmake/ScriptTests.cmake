# Tests that run shell scripts against the built binary and the packaged kit (beside the Catch2 tests).
find_program(BASH_EXECUTABLE bash REQUIRED)

# The kit: cpack builds both packages once (fixture), the other tests use the unpacked tarball.
add_test(NAME kit.package COMMAND ${BASH_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tests/kit/kit.sh package ${CMAKE_BINARY_DIR})
set_tests_properties(kit.package PROPERTIES FIXTURES_SETUP volperf_kit TIMEOUT 300 LABELS "cli;kit")
foreach(mode tarball ldd deb icd gpu-run)
  add_test(NAME kit.${mode} COMMAND ${BASH_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tests/kit/kit.sh ${mode} ${CMAKE_BINARY_DIR})
  set_tests_properties(kit.${mode} PROPERTIES FIXTURES_REQUIRED volperf_kit TIMEOUT 300 LABELS "cli;kit")
endforeach()

# Fleet collection on a real single-node Slurm (root only; exit 77 = skipped, never a pass).
add_test(NAME fleet.slurm COMMAND ${BASH_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tests/fleet/slurm_fleet.sh
         $<TARGET_FILE:volperf> ${CMAKE_SOURCE_DIR})
set_tests_properties(fleet.slurm PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS "cli;fleet")

# The module map (docs/architecture.md): every #include and every module's links against its table, no SQL
# outside store/, and a probe that an include across a forbidden arrow does not compile (volume -> device)
# while one along an allowed arrow does, so the include-path rule is shown to bite.
foreach(check includes sql)
  add_test(NAME layering.${check}
           COMMAND ${BASH_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tests/layering/check_layers.sh ${check} ${CMAKE_SOURCE_DIR})
endforeach()
foreach(probe forbidden allowed)
  add_library(layering_probe_${probe} OBJECT EXCLUDE_FROM_ALL ${CMAKE_SOURCE_DIR}/tests/layering/volume_includes_device.cpp)
  target_link_libraries(layering_probe_${probe} PRIVATE volperf_volume)
  add_test(NAME layering.${probe}_include
           COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target layering_probe_${probe})
endforeach()
target_compile_definitions(layering_probe_allowed PRIVATE VOLPERF_PROBE_ALLOWED)
set_tests_properties(layering.forbidden_include PROPERTIES
  PASS_REGULAR_EXPRESSION "device/discovery.hpp: No such file or directory")
set_tests_properties(layering.includes layering.sql layering.forbidden_include layering.allowed_include
  PROPERTIES LABELS unit TIMEOUT 120)

# The kernels under a second, strict OpenCL implementation: Oclgrind (Debian's oclgrind) checks every memory
# access, data races and API use on tiny frames (`ctest -L oclgrind`; exit 77 without oclgrind = skipped).
foreach(group packet16 packet8 scalar split bench)
  add_test(NAME oclgrind.${group} COMMAND ${BASH_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tests/oclgrind/oclgrind.sh
           $<TARGET_FILE:volperf> ${group})
  set_tests_properties(oclgrind.${group} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 LABELS oclgrind)
endforeach()

# The parsers of outside input under libFuzzer with AddressSanitizer and UBSan (tests/fuzz/README.md): one
# clang build in build/fuzz (fixture), then every harness replays its past findings and fuzzes for
# VOLPERF_FUZZ_SECONDS from its seeds. Exit 77 without clang or libFuzzer = skipped, never passed.
set(VOLPERF_FUZZ_SECONDS 15 CACHE STRING "Seconds each fuzz.* test fuzzes its parser")
set(VOLPERF_FUZZERS qvis nrrd raw_options import transfer_function catalog json brick_summary workload)
add_test(NAME fuzz.build COMMAND ${BASH_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tests/fuzz/fuzz.sh build
         ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/fuzz)
set_tests_properties(fuzz.build PROPERTIES FIXTURES_SETUP volperf_fuzz SKIP_RETURN_CODE 77 TIMEOUT 900
  LABELS fuzz RUN_SERIAL ON)
foreach(name IN LISTS VOLPERF_FUZZERS)
  add_test(NAME fuzz.${name} COMMAND ${BASH_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tests/fuzz/fuzz.sh run
           ${CMAKE_BINARY_DIR}/fuzz ${name} ${VOLPERF_FUZZ_SECONDS})
  set_tests_properties(fuzz.${name} PROPERTIES FIXTURES_REQUIRED volperf_fuzz SKIP_RETURN_CODE 77 TIMEOUT 300
    LABELS fuzz)
endforeach()
