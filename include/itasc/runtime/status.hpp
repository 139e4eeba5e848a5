// The status every cycle method of the runtime returns: what happened and, when it is not Ok,
// a reason a user can act on. The reason is a string literal (no allocation on the cycle path).
#pragma once

#include <cstdint>
#include <string_view>

namespace itasc::runtime {

enum class Status : std::uint8_t {
  Ok,
  WrongSize,         // a vector handed to a component has the wrong length
  NotFinite,         // NaN or infinity in an input (measured state, setpoint, command)
  NotConfigured,     // the component was used before it was given what it needs
  KinematicsFailed,  // forward kinematics or a Jacobian could not be computed
  Singular,          // a VKC or task Jacobian lost rank beyond what damping handles
  SolverFailed,      // the solver reported an error (its own status is in the reason)
  DriverFailed,      // the driver could not read or write
  Finished,          // the application reached its final state; the loop ends
};

std::string_view status_name(Status s);

struct Result {
  Status status = Status::Ok;
  const char* reason = "";  // static text; "" when Ok
  int index = -1;           // the offending entry (joint, output, task) when it helps, else -1

  bool ok() const { return status == Status::Ok; }
  static Result fine() { return {}; }
};

inline Result fail(Status s, const char* reason, int index = -1) { return {s, reason, index}; }

}  // namespace itasc::runtime
