// Exceptions thrown by ikswitch for bad input. Planning failures are never
// exceptions: they come back as results with a reason.
#pragma once

#include <stdexcept>
#include <string>

namespace ikswitch {

/// Bad input from the caller: a malformed model, an unknown link, a pose that
/// is not a rigid transform, a joint vector of the wrong size... The message
/// names what is wrong. (Python sees a ValueError.)
class InvalidInput : public std::invalid_argument {
 public:
  explicit InvalidInput(const std::string& what) : std::invalid_argument(what) {}
};

/// A model that is well formed but outside what an algorithm supports, e.g.
/// asking the analytic IK solver for an arm that is not ortho-parallel.
class UnsupportedModel : public std::invalid_argument {
 public:
  explicit UnsupportedModel(const std::string& what) : std::invalid_argument(what) {}
};

}  // namespace ikswitch
