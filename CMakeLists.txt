cmake_minimum_required(VERSION 3.24)
project(volperf VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
# Unity batches of eight sources: including CLI11, Catch2 and nlohmann-json costs 2-6 s in every translation
# unit, which was most of a cold build on CI's two cores (1,543 s of compile CPU before, 537 s after). Names in
# anonymous namespaces must therefore be unique within a module (a clash fails the build). Configure with
# -DVOLPERF_UNITY_BUILD=OFF for quick incremental builds while editing.
option(VOLPERF_UNITY_BUILD "Compile each module in batches of eight sources" ON)
if(VOLPERF_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
endif()

find_package(SQLite3 REQUIRED)
find_package(OpenCL REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Catch2 2 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PNG REQUIRED)
find_package(Threads REQUIRED)
# libcsv (Debian libcsv-dev) ships no CMake or pkg-config file.
find_path(CSV_INCLUDE_DIR csv.h REQUIRED)
find_library(CSV_LIBRARY csv REQUIRED)

# The git revision is recorded in every run's provenance (a dirty tree is marked as such). It is taken at
# every build, not only when CMake configures, so a rebuilt binary never reports an older commit.
set(VOLPERF_GIT_REVISION_CPP ${CMAKE_BINARY_DIR}/generated/git_revision.cpp)
add_custom_target(volperf_git_revision
  COMMAND ${CMAKE_COMMAND} -DOUT=${VOLPERF_GIT_REVISION_CPP} -DROOT=${CMAKE_SOURCE_DIR}
          -P ${CMAKE_SOURCE_DIR}/cmake/GitRevision.cmake
  BYPRODUCTS ${VOLPERF_GIT_REVISION_CPP}
  COMMENT "Recording the git revision" VERBATIM)
# Outside the unity batches: it changes with every commit, and should not recompile the batch beside it.
set_source_files_properties(${VOLPERF_GIT_REVISION_CPP} PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
configure_file(src/core/build_info.hpp.in ${CMAKE_BINARY_DIR}/generated/build_info.hpp @ONLY)

# Kernels, migrations and the GPU catalog are compiled into the binary so an installed volperf never reads
# source files. The catalog glob is not recursive: db/catalog/log/ holds the curation log, not data.
file(GLOB_RECURSE VOLPERF_RESOURCES CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/kernels/*.cl ${CMAKE_SOURCE_DIR}/kernels/*.h ${CMAKE_SOURCE_DIR}/schema/*.sql)
file(GLOB VOLPERF_CATALOG_RESOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/db/catalog/*.csv)
list(APPEND VOLPERF_RESOURCES ${VOLPERF_CATALOG_RESOURCES})
string(REPLACE ";" "|" VOLPERF_RESOURCE_LIST "${VOLPERF_RESOURCES}")
set(VOLPERF_RESOURCES_CPP ${CMAKE_BINARY_DIR}/generated/resources_data.cpp)
add_custom_command(OUTPUT ${VOLPERF_RESOURCES_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${VOLPERF_RESOURCES_CPP} -DROOT=${CMAKE_SOURCE_DIR}
          "-DFILES=${VOLPERF_RESOURCE_LIST}" -P ${CMAKE_SOURCE_DIR}/cmake/EmbedResources.cmake
  DEPENDS ${VOLPERF_RESOURCES} ${CMAKE_SOURCE_DIR}/cmake/EmbedResources.cmake
  COMMENT "Embedding kernels, schema migrations and the GPU catalog" VERBATIM)

# The libFuzzer build (tests/fuzz/fuzz.sh configures it with clang in build/fuzz): every module with
# AddressSanitizer, UndefinedBehaviorSanitizer (any report aborts) and libFuzzer's coverage instrumentation.
option(VOLPERF_FUZZ "Build the libFuzzer harnesses in tests/fuzz (clang only)" OFF)
if(VOLPERF_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "VOLPERF_FUZZ needs clang++ (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# One static library per module, linked along exactly the arrows of the module map (docs/architecture.md).
# A module's include path holds only its own folder and those of the modules it links (each under
# build/module_include/<module>/<module>, a link to src/<module>), so `#include "device/x.hpp"` from a module
# that may not use the device does not compile. PUBLIC where the module's own headers use the other module.
include(cmake/Modules.cmake)
volperf_module(core LIBS nlohmann_json::nlohmann_json Threads::Threads ${CSV_LIBRARY}
               SOURCES ${VOLPERF_GIT_REVISION_CPP})
add_dependencies(volperf_core volperf_git_revision)
target_include_directories(volperf_core PUBLIC ${CMAKE_BINARY_DIR}/generated)
target_include_directories(volperf_core SYSTEM PUBLIC ${CSV_INCLUDE_DIR})
volperf_module(resources MODULES core SOURCES ${VOLPERF_RESOURCES_CPP})
volperf_module(device MODULES core PRIVATE_MODULES resources LIBS OpenCL::OpenCL)
target_compile_definitions(volperf_device PUBLIC
  CL_HPP_TARGET_OPENCL_VERSION=300 CL_HPP_MINIMUM_OPENCL_VERSION=110 CL_HPP_ENABLE_EXCEPTIONS
  CL_TARGET_OPENCL_VERSION=300)
volperf_module(volume MODULES core PRIVATE_LIBS ZLIB::ZLIB)
volperf_module(store MODULES core PRIVATE_MODULES resources LIBS SQLite::SQLite3)
volperf_module(scene MODULES core volume PRIVATE_LIBS ZLIB::ZLIB)
# The passes over every voxel of a file (reading, statistics, brick summary, generators) at -O3: GCC 12's -O2
# vectorises only loops whose trip count it knows (the "very cheap" cost model), and these loops run over
# rows of any length; at -O2 a pass over a 1 GiB volume took twice as long. A source with its own options is
# compiled outside the unity batches.
set_source_files_properties(src/volume/slabs.cpp src/volume/stats.cpp src/volume/generate.cpp src/volume/phantom.cpp src/volume/resample.cpp src/scene/brick_summary.cpp
  PROPERTIES COMPILE_OPTIONS "-O3")
volperf_module(bench MODULES core device store)
volperf_module(render MODULES core device volume scene PRIVATE_LIBS PNG::PNG)
volperf_module(model MODULES core store LIBS Eigen3::Eigen)
volperf_module(collect MODULES core device volume store scene bench render)
volperf_module(frame MODULES core volume store scene render model)
volperf_module(plan MODULES core store scene model PRIVATE_MODULES resources)
volperf_module(report MODULES core store model plan)
volperf_module(cli MODULES core resources device volume store scene bench render model collect frame plan report
               LIBS CLI11::CLI11)
set(VOLPERF_MODULES core resources device volume store scene bench render model collect frame plan report cli)

# main only hands off to cli. Subcommands register themselves from their own translation units, so the cli
# archive is linked whole.
volperf_module(main WHOLE_MODULES cli EXECUTABLE volperf)

file(GLOB_RECURSE VOLPERF_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/unit/*.cpp)
add_executable(volperf_tests ${VOLPERF_TEST_SOURCES})
# Tests may include every module; src/ first, so headers resolve to their own paths.
target_include_directories(volperf_tests BEFORE PRIVATE ${CMAKE_SOURCE_DIR}/src)
set(VOLPERF_MODULE_TARGETS ${VOLPERF_MODULES})
list(REMOVE_ITEM VOLPERF_MODULE_TARGETS cli)
list(TRANSFORM VOLPERF_MODULE_TARGETS PREPEND volperf_)
target_link_libraries(volperf_tests PRIVATE "$<LINK_LIBRARY:WHOLE_ARCHIVE,volperf_cli>" ${VOLPERF_MODULE_TARGETS}
  Catch2::Catch2)
target_compile_definitions(volperf_tests PRIVATE
  VOLPERF_BINARY="$<TARGET_FILE:volperf>" VOLPERF_TEST_DATA="${CMAKE_SOURCE_DIR}/tests/data"
  VOLPERF_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(volperf_tests volperf)

enable_testing()
include(Catch)
# --warn NoTests: a CTest entry whose name matches no test case (a name that discovery split at ';' or read
# as an option) fails instead of passing without running anything.
# Two labels: a test file that runs the volperf binary (run_volperf, VOLPERF_BINARY) holds command-line tests
# (label cli), every other one unit tests (label unit), so `ctest -L unit` checks the libraries in seconds.
# Catch2's -# tags each test with its file name ([#test_store]), which selects them.
set(VOLPERF_CLI_TEST_FILES "")
set(VOLPERF_UNIT_TEST_SPEC "")
foreach(source IN LISTS VOLPERF_TEST_SOURCES)
  get_filename_component(stem ${source} NAME_WE)
  if(stem MATCHES "^test_")
    file(STRINGS ${source} runs_binary REGEX "run_volperf|VOLPERF_BINARY")
    if(runs_binary)
      list(APPEND VOLPERF_CLI_TEST_FILES "[#${stem}]~[.]")  # hidden tests are registered below
      string(APPEND VOLPERF_UNIT_TEST_SPEC "~[#${stem}]")
    endif()
  endif()
endforeach()
list(JOIN VOLPERF_CLI_TEST_FILES "," VOLPERF_CLI_TEST_SPEC)
catch_discover_tests(volperf_tests TEST_SPEC "-#" "${VOLPERF_UNIT_TEST_SPEC}" EXTRA_ARGS --warn NoTests
  PROPERTIES TIMEOUT 600 LABELS unit)
catch_discover_tests(volperf_tests TEST_SPEC "-#" "${VOLPERF_CLI_TEST_SPEC}" EXTRA_ARGS --warn NoTests
  PROPERTIES TIMEOUT 600 LABELS cli)
# The read-only database tests need a user that file modes bind (root ignores them; CI runs as root): they
# run the binary as 'nobody' through setpriv, and exit 77 where no such user is available, which CTest
# reports as skipped, never as passed. Their tag is hidden, so discovery above does not register them.
add_test(NAME "read-only databases (unprivileged user)" COMMAND volperf_tests "[readonly]")
set_tests_properties("read-only databases (unprivileged user)" PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600
  LABELS cli)
# The same for tests whose precondition a machine may lack: Chromium for the HTML report, a device with image
# support for the 3D image limit. Each exits 77 without it.
add_test(NAME "report HTML in headless Chromium" COMMAND volperf_tests "[chromium]")
add_test(NAME "3D image limit of the device" COMMAND volperf_tests "[image-limit]")
set_tests_properties("report HTML in headless Chromium" PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 LABELS cli)
set_tests_properties("3D image limit of the device" PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 LABELS cli)
include(cmake/ScriptTests.cmake)

# Installation and the collector kit (`cmake --build build --target package`).
include(cmake/Packaging.cmake)
if(VOLPERF_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
