#pragma once
/// \file Error.hpp
/// The one exception type of the project. Host code (and analysis) throws it with a message
/// that names the place, the value and what was expected, e.g.
///   gavel::Config: key 'servo.gain' must be in (0, 1], got 2.5
/// Kernels never throw: device failures go to a flag that the host checks.
#include <stdexcept>
#include <string>

namespace gavel {

class Error : public std::runtime_error {
public:
  explicit Error(const std::string& message)
      : std::runtime_error(message) {}
};

} // namespace gavel
