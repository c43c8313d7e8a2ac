# The pybind11 extension ikswitch._core, installed into the ikswitch package.
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
# Debian's pybind11 2.10 returns corrupt arrays under numpy 2: require PyPI's.
find_package(pybind11 2.12 CONFIG REQUIRED)

pybind11_add_module(_core MODULE src/bindings.cpp src/bind_planning.cpp src/convert.cpp)
target_link_libraries(_core PRIVATE ikswitch::ikswitch)
target_compile_definitions(_core PRIVATE IKSWITCH_VERSION="${PROJECT_VERSION}")
install(TARGETS _core LIBRARY DESTINATION ikswitch)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/urdf/ DESTINATION ikswitch/urdf
        FILES_MATCHING PATTERN "*.urdf" PATTERN "*.json")
