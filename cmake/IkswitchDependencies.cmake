# Finds the third-party libraries and wraps those that export no CMake target
# (orocos-kdl and urdfdom give variables only) in imported targets, so that the
# rest of the build links targets alone.
include_guard(GLOBAL)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fcl 0.6 REQUIRED)           # target: fcl
find_package(orocos_kdl 1.4 REQUIRED)    # variables only
find_package(urdfdom REQUIRED)           # variables only
include(ikswitchOmplTarget)              # ikswitch_deps::ompl

if(NOT TARGET ikswitch_deps::kdl)
  find_library(IKSWITCH_KDL_LIBRARY NAMES orocos-kdl HINTS ${orocos_kdl_LIBRARY_DIRS} REQUIRED)
  add_library(ikswitch_deps::kdl UNKNOWN IMPORTED)
  set_target_properties(ikswitch_deps::kdl PROPERTIES
    IMPORTED_LOCATION "${IKSWITCH_KDL_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${orocos_kdl_INCLUDE_DIRS}"
    INTERFACE_LINK_LIBRARIES Eigen3::Eigen)
endif()

if(NOT TARGET ikswitch_deps::urdfdom)
  add_library(ikswitch_deps::urdfdom INTERFACE IMPORTED)
  set_target_properties(ikswitch_deps::urdfdom PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${urdfdom_INCLUDE_DIRS}"
    INTERFACE_LINK_LIBRARIES "${urdfdom_LIBRARIES}")
endif()

# COIN-OR Clp (static-equilibrium LPs): headers in include/coin, libraries Clp
# and CoinUtils (Debian: coinor-libclp-dev).
if(NOT TARGET ikswitch_deps::clp)
  find_path(IKSWITCH_CLP_INCLUDE_DIR ClpSimplex.hpp PATH_SUFFIXES coin coin-or REQUIRED)
  find_library(IKSWITCH_CLP_LIBRARY NAMES Clp REQUIRED)
  find_library(IKSWITCH_COINUTILS_LIBRARY NAMES CoinUtils REQUIRED)
  add_library(ikswitch_deps::clp INTERFACE IMPORTED)
  set_target_properties(ikswitch_deps::clp PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${IKSWITCH_CLP_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${IKSWITCH_CLP_LIBRARY};${IKSWITCH_COINUTILS_LIBRARY}")
endif()

# Qhull, reentrant C API (libqhull_r; Debian: libqhull-dev), for convex hulls.
if(NOT TARGET ikswitch_deps::qhull)
  find_path(IKSWITCH_QHULL_INCLUDE_DIR libqhull_r/libqhull_r.h REQUIRED)
  find_library(IKSWITCH_QHULL_LIBRARY NAMES qhull_r REQUIRED)
  add_library(ikswitch_deps::qhull UNKNOWN IMPORTED)
  set_target_properties(ikswitch_deps::qhull PROPERTIES
    IMPORTED_LOCATION "${IKSWITCH_QHULL_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${IKSWITCH_QHULL_INCLUDE_DIR}")
endif()

# Assimp (Debian: libassimp-dev), to read mesh files (STL, OBJ, DAE, ...) of
# robot descriptions. Found by hand like the others: the library and its headers
# are all the build needs.
if(NOT TARGET ikswitch_deps::assimp)
  find_path(IKSWITCH_ASSIMP_INCLUDE_DIR assimp/Importer.hpp REQUIRED)
  find_library(IKSWITCH_ASSIMP_LIBRARY NAMES assimp REQUIRED)
  add_library(ikswitch_deps::assimp UNKNOWN IMPORTED)
  set_target_properties(ikswitch_deps::assimp PROPERTIES
    IMPORTED_LOCATION "${IKSWITCH_ASSIMP_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${IKSWITCH_ASSIMP_INCLUDE_DIR}")
endif()
