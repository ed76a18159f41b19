# Included by cpack once per generator (CPACK_PROJECT_CONFIG_FILE). The tarball is the self-contained kit and
# carries the bundled libraries; the .deb leaves them out and depends on Debian's packages instead.
if(CPACK_GENERATOR STREQUAL "DEB")
  set(CPACK_COMPONENTS_ALL runtime)
  set(CPACK_COMPONENT_INCLUDE_TOPLEVEL_DIRECTORY OFF)  # settings of an earlier generator carry over
else()
  set(CPACK_COMPONENTS_ALL runtime bundled_libs)
  # The tarball unpacks into one folder, volperf-VERSION-Linux-ARCH/ (component archives leave it out by
  # default; in a .deb it would become part of every path).
  set(CPACK_COMPONENT_INCLUDE_TOPLEVEL_DIRECTORY ON)
endif()
