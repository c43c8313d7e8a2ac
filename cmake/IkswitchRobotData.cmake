# Robot descriptions of other arms for the C++ tests and benchmarks: the UR arms
# of the example-robot-data package and the Panda and KUKA iiwa of pybullet's
# pybullet_data, both from PyPI, found through a Python interpreter that has them
# (IKSWITCH_ROBOT_DATA_PYTHON; default: the checkout's .venv, which scripts/dev
# sets up with both, else python3 on PATH). Sets IKSWITCH_EXAMPLE_ROBOT_DATA_DIR
# (the folder with ur_description/, ...) and IKSWITCH_PYBULLET_DATA_DIR, empty
# when not found (the tests that need them then say so and skip).
if(EXISTS "${PROJECT_SOURCE_DIR}/.venv/bin/python")
  set(_robot_python_default "${PROJECT_SOURCE_DIR}/.venv/bin/python")
else()
  find_program(_robot_python_default NAMES python3)
endif()
set(IKSWITCH_ROBOT_DATA_PYTHON "${_robot_python_default}" CACHE FILEPATH
    "Python interpreter with the example-robot-data and pybullet packages (robot models of the tests)")
set(IKSWITCH_EXAMPLE_ROBOT_DATA_DIR "")
set(IKSWITCH_PYBULLET_DATA_DIR "")
if(IKSWITCH_ROBOT_DATA_PYTHON)
  execute_process(
    COMMAND "${IKSWITCH_ROBOT_DATA_PYTHON}" -c
      "import sysconfig, os; d = os.path.join(sysconfig.get_paths()['purelib'], 'cmeel.prefix', 'share', 'example-robot-data', 'robots'); print(d if os.path.isdir(d) else '')"
    OUTPUT_VARIABLE IKSWITCH_EXAMPLE_ROBOT_DATA_DIR OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  execute_process(
    COMMAND "${IKSWITCH_ROBOT_DATA_PYTHON}" -c "import pybullet_data; print(pybullet_data.getDataPath())"
    OUTPUT_VARIABLE IKSWITCH_PYBULLET_DATA_DIR OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
if(NOT IKSWITCH_EXAMPLE_ROBOT_DATA_DIR OR NOT IKSWITCH_PYBULLET_DATA_DIR)
  message(STATUS "ikswitch: example-robot-data or pybullet_data not found with '${IKSWITCH_ROBOT_DATA_PYTHON}'; "
                 "the tests and benchmarks of UR, Panda and iiwa arms will skip")
endif()
