# The ikswitch C++ library. Public headers use Eigen and OMPL; KDL, FCL and
# urdfdom stay private.
# Sources by pipeline stage (the headers in include/ikswitch/ mirror them):
#   core/      poses, errors, OMPL helpers
#   model/     arms (URDF, FK, IK), rigid bodies, meshes (assimp), package URIs, convex hulls,
#              the closed-chain system
#   collision/ the FCL collision world
#   stage1/    closed-chain tracking, the goal, the search trees, the global path and
#              the IK-switch planner (object SE(3) trees)
#   stage2/    IK-switch moves: placements, static equilibrium, the free arm's transit
#   timing/    post-processing (the transfers merged and shortcut: the planner returns
#              geometric plans) and the timing of each segment (splines, TOPP-RA's
#              problem, smoothed laws, knots on the closed chain; the Python pipeline,
#              ikswitch.timing, solves TOPP-RA with toppra)
#   baseline/  the OMPL constrained-planning peer
set(IKSWITCH_SOURCES
  src/core/pose_utils.cpp
  src/model/arm.cpp
  src/model/ik_geometry.cpp
  src/model/opw_ik.cpp
  src/model/ur_ik.cpp
  src/model/pieper_ik.cpp
  src/model/analytic_ik.cpp
  src/model/redundant_ik.cpp
  src/model/numeric_ik.cpp
  src/model/urdf_loader.cpp
  src/model/resource_resolver.cpp
  src/model/mesh_loader.cpp
  src/model/geometry.cpp
  src/model/convex_hull.cpp
  src/model/closed_chain_system.cpp
  src/model/chain_motion.cpp
  src/collision/collision_world.cpp
  src/collision/motion_bounds.cpp
  src/stage1/closed_chain_path.cpp
  src/stage1/composite_state_space.cpp
  src/stage1/object_pose_goal.cpp
  src/stage1/composite_validity_checker.cpp
  src/stage1/global_path.cpp
  src/stage1/search_trees.cpp
  src/stage1/ikswitch_planner.cpp
  src/stage2/switch_planner.cpp
  src/stage2/switch_memory.cpp
  src/stage2/static_equilibrium.cpp
  src/stage2/placement.cpp
  src/timing/post_processing.cpp
  src/timing/joint_path.cpp
  src/timing/time_law.cpp
  src/timing/segment_timing.cpp
  src/baseline/closed_chain_constraint.cpp
  src/baseline/constrained_planner.cpp
  src/planning.cpp
  src/planner_parameters.cpp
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
# Internal headers (src/<stage>/*.hpp) are included as "<stage>/name.hpp".
target_include_directories(ikswitch PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(ikswitch
  PUBLIC Eigen3::Eigen ikswitch_deps::ompl
  PRIVATE $<BUILD_INTERFACE:ikswitch_deps::kdl> $<BUILD_INTERFACE:ikswitch_deps::urdfdom> $<BUILD_INTERFACE:fcl>
          $<BUILD_INTERFACE:ikswitch_deps::clp> $<BUILD_INTERFACE:ikswitch_deps::qhull>
          $<BUILD_INTERFACE:ikswitch_deps::assimp>)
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
