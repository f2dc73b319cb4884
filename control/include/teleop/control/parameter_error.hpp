#pragma once
// Typed exception of the control library: a constructor or validate() was given a parameter that
// breaks its rules (the message names the field, the value and what is allowed).
#include "teleop/core/error.hpp"

namespace teleop::control {

/// Thrown by constructors and validate() of control/ on a bad parameter (never on the 1 kHz path).
class ParameterError : public Error {
 public:
  using Error::Error;
};

}  // namespace teleop::control
