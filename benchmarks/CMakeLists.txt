# Google Benchmark micro-benchmarks of the kinematics and collision queries.
# Build with -DIKSWITCH_BUILD_BENCHMARKS=ON (Release), run build/.../benchmarks/bench_kinematics.
find_package(benchmark REQUIRED)

add_executable(bench_kinematics bench_kinematics.cpp)
target_link_libraries(bench_kinematics PRIVATE ikswitch::ikswitch benchmark::benchmark)
target_compile_definitions(bench_kinematics PRIVATE IKSWITCH_URDF_DIR="${PROJECT_SOURCE_DIR}/urdf")
target_compile_options(bench_kinematics PRIVATE -Wall -Wextra -Wpedantic)
# The robot descriptions of other arm families (see tests/cpp/robot_models.hpp).
include(IkswitchRobotData)
target_include_directories(bench_kinematics PRIVATE ${PROJECT_SOURCE_DIR}/tests/cpp)
target_compile_definitions(bench_kinematics PRIVATE
  IKSWITCH_EXAMPLE_ROBOT_DATA_DIR="${IKSWITCH_EXAMPLE_ROBOT_DATA_DIR}"
  IKSWITCH_PYBULLET_DATA_DIR="${IKSWITCH_PYBULLET_DATA_DIR}")

# Robot descriptions with meshes (UR5, Panda, iiwa from PyPI packages, found as above): the
# validity check per mesh mode against the VS060 cell, and the cost of loading.
add_executable(bench_models bench_models.cpp)
target_link_libraries(bench_models PRIVATE ikswitch::ikswitch benchmark::benchmark)
target_include_directories(bench_models PRIVATE ${PROJECT_SOURCE_DIR}/tests/cpp)
target_compile_definitions(bench_models PRIVATE IKSWITCH_URDF_DIR="${PROJECT_SOURCE_DIR}/urdf"
  IKSWITCH_EXAMPLE_ROBOT_DATA_DIR="${IKSWITCH_EXAMPLE_ROBOT_DATA_DIR}"
  IKSWITCH_PYBULLET_DATA_DIR="${IKSWITCH_PYBULLET_DATA_DIR}")
target_compile_options(bench_models PRIVATE -Wall -Wextra -Wpedantic)
