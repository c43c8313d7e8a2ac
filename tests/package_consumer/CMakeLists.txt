# A project outside ikswitch that uses the installed package.
cmake_minimum_required(VERSION 3.22)
project(ikswitch_consumer LANGUAGES CXX)
find_package(ikswitch CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE ikswitch::ikswitch)
target_compile_definitions(consumer PRIVATE URDF_DIR="${ikswitch_URDF_DIR}")
