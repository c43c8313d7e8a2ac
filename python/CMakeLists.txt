# The pybind11 extension ikswitch._core, installed into the ikswitch package.
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
# Debian's pybind11 2.10 returns corrupt arrays under numpy 2: require PyPI's.
find_package(pybind11 2.12 CONFIG REQUIRED)

pybind11_add_module(_core MODULE src/bindings.cpp src/bind_model.cpp src/bind_collision.cpp src/bind_planning.cpp
                    src/bind_stage2.cpp src/bind_timing.cpp src/convert.cpp)
target_link_libraries(_core PRIVATE ikswitch::ikswitch)
# What the module was built with, for benchmark reports (ikswitch._core.build_info()).
# OMPL 1.5's config.h leaves OMPL_VERSION empty and KDL has no
# version header, so these come from CMake's package versions.
set(_ikswitch_build_type "${CMAKE_BUILD_TYPE}")
if(NOT _ikswitch_build_type)
  set(_ikswitch_build_type "none")
endif()
target_compile_definitions(_core PRIVATE
  IKSWITCH_VERSION="${PROJECT_VERSION}"
  IKSWITCH_BUILD_TYPE="${_ikswitch_build_type}"
  IKSWITCH_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
  IKSWITCH_OMPL_VERSION="${OMPL_VERSION}"
  IKSWITCH_KDL_VERSION="${orocos_kdl_VERSION}"
  IKSWITCH_EIGEN_VERSION="${Eigen3_VERSION}")
install(TARGETS _core LIBRARY DESTINATION ikswitch)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/urdf/ DESTINATION ikswitch/urdf
        FILES_MATCHING PATTERN "*.urdf" PATTERN "*.json")
