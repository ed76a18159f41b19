# The collector kit (`cmake --build build --target package`): a relocatable tarball that runs on a GPU node
# without installing anything, and a .deb for fleets that install packages.
#
# Layout (the tarball's top folder, or /usr in the .deb):
#   bin/volperf, bin/volperf-gpu-run        the binary (RPATH $ORIGIN/../lib) and the one-shot GPU run
#   lib/                                    tarball only: every shared library volperf needs beyond glibc,
#                                           libstdc++ and libgcc (SQLite, libpng, zlib, libcsv, OpenCL loader)
#   share/volperf/db/volumes/               the shipped volumes
#   share/volperf/db/workloads/             example workload files (plan --workload)
#   share/volperf/scripts/                  nightly, systemd units, Slurm array and merge
#
# Components keep the two packages apart: "bundled_libs" goes into the tarball only, so the .deb depends on
# Debian's packages (found by dpkg-shlibdeps) instead of carrying copies of them.

set_target_properties(volperf PROPERTIES INSTALL_RPATH "\$ORIGIN/../lib")

install(TARGETS volperf RUNTIME_DEPENDENCY_SET volperf_runtime_libs RUNTIME DESTINATION bin COMPONENT runtime)
install(PROGRAMS ${CMAKE_SOURCE_DIR}/scripts/volperf-gpu-run DESTINATION bin COMPONENT runtime)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/db/volumes ${CMAKE_SOURCE_DIR}/db/workloads DESTINATION share/volperf/db COMPONENT runtime)
install(PROGRAMS ${CMAKE_SOURCE_DIR}/scripts/nightly DESTINATION share/volperf/scripts COMPONENT runtime)
install(PROGRAMS ${CMAKE_SOURCE_DIR}/scripts/slurm/submit ${CMAKE_SOURCE_DIR}/scripts/slurm/collect-array.sbatch
                 ${CMAKE_SOURCE_DIR}/scripts/slurm/merge.sbatch
        DESTINATION share/volperf/scripts/slurm COMPONENT runtime)
install(FILES ${CMAKE_SOURCE_DIR}/scripts/systemd/volperf-nightly.service
              ${CMAKE_SOURCE_DIR}/scripts/systemd/volperf-nightly.timer
        DESTINATION share/volperf/scripts/systemd COMPONENT runtime)

# glibc, the C++ runtime and the kernel's vDSO are the node's own (a bundled libc breaks against the
# node's loader); everything else volperf links is copied. EXCLUDE_FROM_ALL: a plain `cmake --install`
# into /usr/local must not drop a private libOpenCL.so.1 beside the system's.
install(RUNTIME_DEPENDENCY_SET volperf_runtime_libs DESTINATION lib COMPONENT bundled_libs EXCLUDE_FROM_ALL
  PRE_EXCLUDE_REGEXES "^linux-vdso" "^ld-linux" "^libc\\.so" "^libm\\.so" "^libmvec" "^libdl\\.so"
                      "^libpthread\\.so" "^librt\\.so" "^libstdc\\+\\+\\.so" "^libgcc_s\\.so"
  POST_EXCLUDE_REGEXES "/ld-linux[^/]*$" "/libc\\.so[^/]*$" "/libm\\.so[^/]*$")

set(CPACK_PACKAGE_NAME volperf)
set(CPACK_PACKAGE_VENDOR "volperf")
set(CPACK_PACKAGE_CONTACT "volperf maintainers <volperf@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Measures an OpenCL volume ray caster and predicts which GPU a data set needs")
set(CPACK_PACKAGE_FILE_NAME "volperf-${PROJECT_VERSION}-Linux-${CMAKE_SYSTEM_PROCESSOR}")
set(CPACK_GENERATOR "TGZ;DEB")
set(CPACK_STRIP_FILES ON)
# One package per generator holding the components that generator lists (cmake/CPackPerGenerator.cmake).
set(CPACK_ARCHIVE_COMPONENT_INSTALL ON)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_GROUPING ALL_COMPONENTS_IN_ONE)
set(CPACK_COMPONENTS_ALL runtime bundled_libs)
set(CPACK_PROJECT_CONFIG_FILE ${CMAKE_SOURCE_DIR}/cmake/CPackPerGenerator.cmake)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
# Any OpenCL driver will do: PoCL on a CPU, the vendor's ICD on a GPU node.
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "opencl-icd")
include(CPack)
