# volperf_module(<name> [MODULES m...] [PRIVATE_MODULES m...] [WHOLE_MODULES m...] [LIBS t...]
#                [PRIVATE_LIBS t...] [SOURCES f...] [EXECUTABLE <target>])
# Builds src/<name>/*.cpp as the static library volperf_<name> (or, with EXECUTABLE, as that program) that
# links the named modules and nothing else of volperf. Its include path is build/module_include/<name>,
# which holds one entry, <name> -> src/<name>: a module reaches another's headers only through a link.
# WHOLE_MODULES are linked whole (every object, so their static registrations run).
set(VOLPERF_MODULE_INCLUDE_ROOT ${CMAKE_BINARY_DIR}/module_include)

function(volperf_module name)
  cmake_parse_arguments(M "" "EXECUTABLE" "MODULES;PRIVATE_MODULES;WHOLE_MODULES;LIBS;PRIVATE_LIBS;SOURCES" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${name}/*.cpp)
  if(M_EXECUTABLE)
    set(target ${M_EXECUTABLE})
    add_executable(${target} ${sources} ${M_SOURCES})
  else()
    set(target volperf_${name})
    add_library(${target} STATIC ${sources} ${M_SOURCES})
  endif()
  set(root ${VOLPERF_MODULE_INCLUDE_ROOT}/${name})
  file(MAKE_DIRECTORY ${root})
  if(NOT EXISTS ${root}/${name})
    file(CREATE_LINK ${CMAKE_SOURCE_DIR}/src/${name} ${root}/${name} SYMBOLIC)
  endif()
  target_include_directories(${target} PUBLIC ${root})
  list(TRANSFORM M_MODULES PREPEND volperf_)
  list(TRANSFORM M_PRIVATE_MODULES PREPEND volperf_)
  target_link_libraries(${target} PUBLIC ${M_MODULES} ${M_LIBS} PRIVATE ${M_PRIVATE_MODULES} ${M_PRIVATE_LIBS})
  foreach(whole IN LISTS M_WHOLE_MODULES)
    target_link_libraries(${target} PRIVATE "$<LINK_LIBRARY:WHOLE_ARCHIVE,volperf_${whole}>")
  endforeach()
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wno-ignored-attributes)
endfunction()
