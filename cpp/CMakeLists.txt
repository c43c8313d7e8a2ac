# The ikswitch C++ library. Public headers use Eigen and OMPL; KDL, FCL and
# urdfdom stay private.
set(IKSWITCH_SOURCES
  src/arm.cpp
  src/pose_utils.cpp
  src/opw_ik.cpp
  src/numeric_ik.cpp
  src/urdf_loader.cpp
  src/geometry.cpp
  src/collision_world.cpp
  src/closed_chain_system.cpp
  src/closed_chain_path.cpp
  src/composite_state_space.cpp
  src/closed_chain_constraint.cpp
  src/ikswitch_planner.cpp
  src/planning.cpp
  src/regrasp_planner.cpp
  src/static_equilibrium.cpp
  src/placement.cpp
  src/time_parameterization.cpp
)

# The Python module links the library statically (one self-contained extension);
# everything else gets the installable shared library.
if(IKSWITCH_BUILD_PYTHON)
  add_library(ikswitch STATIC ${IKSWITCH_SOURCES})
  set_target_properties(ikswitch PROPERTIES POSITION_INDEPENDENT_CODE ON)
else()
  add_library(ikswitch SHARED ${IKSWITCH_SOURCES})
  set_target_properties(ikswitch PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
endif()
add_library(ikswitch::ikswitch ALIAS ikswitch)

target_include_directories(ikswitch PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(ikswitch
  PUBLIC Eigen3::Eigen ikswitch_deps::ompl
  PRIVATE $<BUILD_INTERFACE:ikswitch_deps::kdl> $<BUILD_INTERFACE:ikswitch_deps::urdfdom> $<BUILD_INTERFACE:fcl>
          $<BUILD_INTERFACE:ikswitch_deps::clp> $<BUILD_INTERFACE:ikswitch_deps::qhull>)
target_compile_options(ikswitch PRIVATE -Wall -Wextra -Wpedantic)

if(NOT IKSWITCH_BUILD_PYTHON)
  include(GNUInstallDirs)
  include(CMakePackageConfigHelpers)
  install(TARGETS ikswitch EXPORT ikswitchTargets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
    INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(DIRECTORY include/ikswitch DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT ikswitchTargets NAMESPACE ikswitch:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ikswitch)
  configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/ikswitchConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/ikswitchConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ikswitch
    PATH_VARS CMAKE_INSTALL_DATADIR)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/ikswitchConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/ikswitchConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/ikswitchConfigVersion.cmake
                ${PROJECT_SOURCE_DIR}/cmake/ikswitchOmplTarget.cmake
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ikswitch)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/urdf/ DESTINATION ${CMAKE_INSTALL_DATADIR}/ikswitch/urdf
    FILES_MATCHING PATTERN "*.urdf" PATTERN "*.json")
endif()
