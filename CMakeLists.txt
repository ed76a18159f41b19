cmake_minimum_required(VERSION 3.24)
project(volperf VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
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

file(GLOB_RECURSE VOLPERF_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.cpp)
list(REMOVE_ITEM VOLPERF_CORE_SOURCES ${CMAKE_SOURCE_DIR}/src/main.cpp)
add_library(volperf_core STATIC ${VOLPERF_CORE_SOURCES} ${VOLPERF_RESOURCES_CPP} ${VOLPERF_GIT_REVISION_CPP})
add_dependencies(volperf_core volperf_git_revision)
target_include_directories(volperf_core PUBLIC ${CMAKE_SOURCE_DIR}/src ${CMAKE_BINARY_DIR}/generated)
target_compile_definitions(volperf_core PUBLIC
  CL_HPP_TARGET_OPENCL_VERSION=300 CL_HPP_MINIMUM_OPENCL_VERSION=110 CL_HPP_ENABLE_EXCEPTIONS
  CL_TARGET_OPENCL_VERSION=300)
target_link_libraries(volperf_core PUBLIC SQLite::SQLite3 OpenCL::OpenCL Eigen3::Eigen CLI11::CLI11
  nlohmann_json::nlohmann_json ZLIB::ZLIB PNG::PNG Threads::Threads ${CSV_LIBRARY})
target_include_directories(volperf_core SYSTEM PUBLIC ${CSV_INCLUDE_DIR})
target_compile_options(volperf_core PRIVATE -Wall -Wextra -Wno-ignored-attributes)

# Subcommands register themselves from their own translation units, so the archive is linked whole.
add_executable(volperf src/main.cpp)
target_link_libraries(volperf PRIVATE "$<LINK_LIBRARY:WHOLE_ARCHIVE,volperf_core>")

file(GLOB_RECURSE VOLPERF_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/unit/*.cpp)
add_executable(volperf_tests ${VOLPERF_TEST_SOURCES})
target_link_libraries(volperf_tests PRIVATE "$<LINK_LIBRARY:WHOLE_ARCHIVE,volperf_core>" Catch2::Catch2)
target_compile_definitions(volperf_tests PRIVATE
  VOLPERF_BINARY="$<TARGET_FILE:volperf>" VOLPERF_TEST_DATA="${CMAKE_SOURCE_DIR}/tests/data"
  VOLPERF_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(volperf_tests volperf)

enable_testing()
include(Catch)
# --warn NoTests: a CTest entry whose name matches no test case (a name that discovery split at ';' or read
# as an option) fails instead of passing without running anything.
catch_discover_tests(volperf_tests EXTRA_ARGS --warn NoTests PROPERTIES TIMEOUT 600)
# The read-only database tests need a user that file modes bind (root ignores them; CI runs as root): they
# run the binary as 'nobody' through setpriv, and exit 77 where no such user is available, which CTest
# reports as skipped, never as passed. Their tag is hidden, so discovery above does not register them.
add_test(NAME "read-only databases (unprivileged user)" COMMAND volperf_tests "[readonly]")
set_tests_properties("read-only databases (unprivileged user)" PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
# The same for tests whose precondition a machine may lack: Chromium for the HTML report, a device with image
# support for the 3D image limit. Each exits 77 without it.
add_test(NAME "report HTML in headless Chromium" COMMAND volperf_tests "[chromium]")
add_test(NAME "3D image limit of the device" COMMAND volperf_tests "[image-limit]")
set_tests_properties("report HTML in headless Chromium" "3D image limit of the device" PROPERTIES
  SKIP_RETURN_CODE 77 TIMEOUT 600)
include(cmake/ScriptTests.cmake)

# Installation and the collector kit (`cmake --build build --target package`).
include(cmake/Packaging.cmake)
