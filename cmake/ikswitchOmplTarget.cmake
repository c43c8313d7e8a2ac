# Defines the imported target ikswitch_deps::ompl. OMPL 1.5 exports variables
# only, and ${OMPL_LIBRARIES} also names boost libraries whose .so links exist
# only with the boost -dev packages; ikswitch needs libompl itself (and the
# boost headers that OMPL's headers include). Used by the build and installed
# with the package config, since ikswitch's public headers include OMPL.
include_guard(GLOBAL)
if(NOT TARGET ikswitch_deps::ompl)
  find_package(ompl 1.5 QUIET)
  if(NOT ompl_FOUND)
    find_package(OMPL 1.5 REQUIRED)
  endif()
  find_library(IKSWITCH_OMPL_LIBRARY NAMES ompl HINTS ${OMPL_LIBRARY_DIRS} REQUIRED)
  add_library(ikswitch_deps::ompl UNKNOWN IMPORTED)
  set_target_properties(ikswitch_deps::ompl PROPERTIES
    IMPORTED_LOCATION "${IKSWITCH_OMPL_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${OMPL_INCLUDE_DIRS}")
endif()
