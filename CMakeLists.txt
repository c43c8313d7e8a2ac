cmake_minimum_required(VERSION 3.22)
project(ikswitch VERSION 0.1.0 DESCRIPTION "Closed-chain multi-arm manipulation planning with IK-switch regrasps" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(IKSWITCH_BUILD_TESTS "Build the C++ tests" OFF)
option(IKSWITCH_BUILD_BENCHMARKS "Build the C++ benchmarks" OFF)
option(IKSWITCH_BUILD_PYTHON "Build the pybind11 module" OFF)
# AddressSanitizer + UndefinedBehaviorSanitizer on the library, tests and
# benchmarks (a debugging build: scripts/dev test builds one in build/asan).
option(IKSWITCH_SANITIZE "Build with -fsanitize=address,undefined" OFF)
if(SKBUILD)
  set(IKSWITCH_BUILD_PYTHON ON)
endif()

if(IKSWITCH_SANITIZE)
  if(IKSWITCH_BUILD_PYTHON)
    message(FATAL_ERROR "IKSWITCH_SANITIZE: the Python module cannot be sanitized (the interpreter is not)")
  endif()
  # Directory-wide, so the library, the tests and the benchmarks all get it.
  # Any UB report fails the run (no recovery).
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # Eigen switches to its own offset-pointer aligned allocator under ASan
  # (Eigen/src/Core/util/Memory.h tests __SANITIZE_ADDRESS__), while the
  # uninstrumented KDL and OMPL free the same Eigen objects with plain free():
  # ASan then reports a bad-free inside KDL::ChainIkSolverPos_LMA and
  # ompl::base::ProjectionMatrix::ComputeRandom (seen in the first sanitizer
  # run; not a bug of either library). glibc's malloc is
  # 16-byte aligned on x86-64, which is what the uninstrumented build assumes:
  # the same setting for both sides.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(IkswitchDependencies)

add_subdirectory(cpp)

if(IKSWITCH_BUILD_TESTS AND NOT IKSWITCH_BUILD_PYTHON)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()
if(IKSWITCH_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(IKSWITCH_BUILD_PYTHON)
  add_subdirectory(python)
endif()
