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
