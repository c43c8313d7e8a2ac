find_package(GTest REQUIRED)

add_executable(ikswitch_cpp_tests
  test_kinematics.cpp
  test_ik.cpp
  test_collision.cpp
  test_bad_input.cpp
  test_planner.cpp
  test_closed_chain_constraint.cpp
  test_static_equilibrium.cpp
  test_placement.cpp
  test_time_parameterization.cpp)
target_link_libraries(ikswitch_cpp_tests PRIVATE ikswitch::ikswitch GTest::gtest_main)
target_compile_definitions(ikswitch_cpp_tests PRIVATE IKSWITCH_URDF_DIR="${PROJECT_SOURCE_DIR}/urdf")
include(GoogleTest)
gtest_discover_tests(ikswitch_cpp_tests DISCOVERY_TIMEOUT 60)

# An outside project built against the installed package: install into a
# scratch prefix, then configure and build tests/package_consumer against it.
# Not in the sanitizer build: the consumer is an ordinary (uninstrumented)
# project, which cannot load an ASan-instrumented library (the ASan runtime
# must be linked first), and packaging does not depend on the sanitizer.
if(NOT IKSWITCH_SANITIZE)
add_test(NAME package_consumer
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DBUILD_DIR=${CMAKE_BINARY_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package_consumer
    -DGENERATOR=${CMAKE_GENERATOR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/package_consumer.cmake)
endif()
