# Installs the built library into a scratch prefix (with INSTALL_CMAKE, the
# CMake that configured the build), moves the prefix to another folder whose
# path has a space in it (a relocated install), then configures, builds and
# runs the outside project in tests/package_consumer against that prefix alone,
# with the CMake running this script.
message(STATUS "consumer built with CMake ${CMAKE_VERSION} (${CMAKE_COMMAND})")
file(REMOVE_RECURSE ${WORK_DIR})
execute_process(COMMAND ${INSTALL_CMAKE} --install ${BUILD_DIR} --prefix ${WORK_DIR}/staging
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(rc)
  message(FATAL_ERROR "install failed")
endif()
set(prefix "${WORK_DIR}/relocated prefix")
file(RENAME ${WORK_DIR}/staging "${prefix}")
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/package_consumer -B ${WORK_DIR}/build -G ${GENERATOR}
                        "-DCMAKE_PREFIX_PATH=${prefix}" "-DEXPECTED_PREFIX=${prefix}" RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "configuring the consumer against the installed package failed")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR}/build RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "building the consumer failed")
endif()
execute_process(COMMAND ${WORK_DIR}/build/consumer RESULT_VARIABLE rc OUTPUT_VARIABLE out)
message(STATUS "consumer printed: ${out}")
if(rc)
  message(FATAL_ERROR "the consumer failed")
endif()
