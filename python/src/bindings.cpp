// Python bindings of the ikswitch C++ library (module ikswitch._core).
// Poses are 4x4 numpy arrays, joint vectors 1-D arrays, batches 2-D (or 3-D
// for poses). Long computations release the GIL.
#include <pybind11/pybind11.h>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <coin/ClpConfig.h>  // CLP_VERSION
#include <fcl/config.h>      // FCL_VERSION

#include <string>

#include <ikswitch/core/error.hpp>

#include "bindings.hpp"

namespace py = pybind11;
using namespace ikswitch;
using namespace ikswitch::py_bind;

PYBIND11_MODULE(_core, m) {
  m.doc() = "ikswitch C++ core: kinematics, inverse kinematics and collision checking";
  m.attr("__version__") = IKSWITCH_VERSION;
  m.def("build_info", [] {
    py::dict d;
    d["version"] = IKSWITCH_VERSION;
    d["build_type"] = IKSWITCH_BUILD_TYPE;
    d["compiler"] = IKSWITCH_COMPILER;
    d["ompl"] = IKSWITCH_OMPL_VERSION;
    d["fcl"] = FCL_VERSION;
    d["kdl"] = IKSWITCH_KDL_VERSION;
    d["eigen"] = IKSWITCH_EIGEN_VERSION;
    d["clp"] = CLP_VERSION;
    d["pybind11"] = std::to_string(PYBIND11_VERSION_MAJOR) + "." + std::to_string(PYBIND11_VERSION_MINOR) + "." +
                    std::to_string(PYBIND11_VERSION_PATCH);
    return d;
  }, "The build type, compiler and library versions this module was built with (a dict of strings).");
  py::register_exception<InvalidInput>(m, "InvalidInputError", PyExc_ValueError);
  py::register_exception<UnsupportedModel>(m, "UnsupportedModelError", PyExc_ValueError);

  // One file per pipeline stage, as in cpp/.
  bindModel(m);
  bindCollision(m);
  bindPlanning(m);
  bindStage2(m);
  bindTiming(m);
}
