# Tests that run shell scripts against the built binary and the packaged kit (beside the Catch2 tests).
find_program(BASH_EXECUTABLE bash REQUIRED)

# The kit: cpack builds both packages once (fixture), the other tests use the unpacked tarball.
add_test(NAME kit.package COMMAND ${BASH_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tests/kit/kit.sh package ${CMAKE_BINARY_DIR})
set_tests_properties(kit.package PROPERTIES FIXTURES_SETUP volperf_kit TIMEOUT 300)
foreach(mode tarball ldd deb icd gpu-run)
  add_test(NAME kit.${mode} COMMAND ${BASH_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tests/kit/kit.sh ${mode} ${CMAKE_BINARY_DIR})
  set_tests_properties(kit.${mode} PROPERTIES FIXTURES_REQUIRED volperf_kit TIMEOUT 300)
endforeach()

# Fleet collection on a real single-node Slurm (root only; exit 77 = skipped, never a pass).
add_test(NAME fleet.slurm COMMAND ${BASH_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tests/fleet/slurm_fleet.sh
         $<TARGET_FILE:volperf> ${CMAKE_SOURCE_DIR})
set_tests_properties(fleet.slurm PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
