find_package(GTest REQUIRED)

# One folder per pipeline stage, as in cpp/.
add_executable(ikswitch_cpp_tests
  model/test_kinematics.cpp
  model/test_ik.cpp
  model/test_ik_families.cpp
  model/test_meshes.cpp
  model/test_chain_motion.cpp
  collision/test_collision.cpp
  collision/test_mesh_filters.cpp
  collision/test_motion_check.cpp
  test_bad_input.cpp
  test_planner_parameters.cpp
  stage1/test_planner.cpp
  stage1/test_search_trees.cpp
  stage1/test_planner_robustness.cpp
  stage2/test_switch_planner.cpp
  stage2/test_switch_memory.cpp
  stage2/test_static_equilibrium.cpp
  stage2/test_placement.cpp
  timing/test_segment_timing.cpp
  timing/test_post_processing.cpp
  baseline/test_closed_chain_constraint.cpp
  baseline/test_constrained_planner.cpp)
# fcl: the mesh filters test checks the world against plain FCL.
target_link_libraries(ikswitch_cpp_tests PRIVATE ikswitch::ikswitch fcl GTest::gtest_main)
target_compile_definitions(ikswitch_cpp_tests PRIVATE IKSWITCH_URDF_DIR="${PROJECT_SOURCE_DIR}/urdf")
# Robot descriptions from PyPI (UR, Panda, iiwa, ...) for the tests of other arm families.
include(IkswitchRobotData)
target_compile_definitions(ikswitch_cpp_tests PRIVATE
  IKSWITCH_EXAMPLE_ROBOT_DATA_DIR="${IKSWITCH_EXAMPLE_ROBOT_DATA_DIR}"
  IKSWITCH_PYBULLET_DATA_DIR="${IKSWITCH_PYBULLET_DATA_DIR}")
include(GoogleTest)
gtest_discover_tests(ikswitch_cpp_tests DISCOVERY_TIMEOUT 60)

# An outside project built against the installed package: install into a
# scratch prefix, move the prefix elsewhere (a relocated install), then
# configure and build tests/package_consumer against it.
# Not in the sanitizer build: the consumer is an ordinary (uninstrumented)
# project, which cannot load an ASan-instrumented library (the ASan runtime
# must be linked first), and packaging does not depend on the sanitizer.
#
# The consumer runs with the CMake of this build and, where they exist and are
# other versions, with Debian's /usr/bin/cmake (what a user of the distribution
# has) and with IKSWITCH_CONSUMER_CMAKE (scripts/dev passes the cmake its
# caller's PATH names): a package config must work with CMake 3.25 as well as
# with current releases.
if(NOT IKSWITCH_SANITIZE)
  set(IKSWITCH_CONSUMER_CMAKE "" CACHE FILEPATH "Another cmake to build the package consumer test with")
  set(_consumer_versions "${CMAKE_VERSION}")
  add_test(NAME package_consumer
    COMMAND ${CMAKE_COMMAND}
      -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DINSTALL_CMAKE=${CMAKE_COMMAND}
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package_consumer -DGENERATOR=${CMAKE_GENERATOR}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/package_consumer.cmake)
  foreach(_cmake /usr/bin/cmake ${IKSWITCH_CONSUMER_CMAKE})
    if(NOT EXISTS "${_cmake}")
      continue()
    endif()
    execute_process(COMMAND "${_cmake}" --version OUTPUT_VARIABLE _out RESULT_VARIABLE _rc)
    string(REGEX MATCH "cmake version ([0-9.]+)" _match "${_out}")
    set(_version "${CMAKE_MATCH_1}")
    if(_rc OR NOT _version OR _version IN_LIST _consumer_versions)
      continue()
    endif()
    list(APPEND _consumer_versions "${_version}")
    # Installed by this build's CMake (its install scripts are its own), consumed by the other one.
    add_test(NAME package_consumer_cmake_${_version}
      COMMAND "${_cmake}"
        -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DINSTALL_CMAKE=${CMAKE_COMMAND}
        -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package_consumer_${_version} -DGENERATOR=${CMAKE_GENERATOR}
        -P ${CMAKE_CURRENT_SOURCE_DIR}/package_consumer.cmake)
  endforeach()
endif()
