# Included by cpack once per generator (CPACK_PROJECT_CONFIG_FILE). The tarball is the self-contained kit and
# carries the bundled libraries; the .deb leaves them out and depends on Debian's packages instead.
if(CPACK_GENERATOR STREQUAL "DEB")
  set(CPACK_COMPONENTS_ALL runtime)
else()
  set(CPACK_COMPONENTS_ALL runtime bundled_libs)
endif()
