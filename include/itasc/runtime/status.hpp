// The runtime's one status vocabulary (as the solver's: StatusCode + Status).
//   Status   what every noexcept call of the runtime returns: a code and, when it is not fine,
//            a reason a user can act on (a string literal: nothing allocates on the cycle path).
//   Outcome  what a run-time change (enable a task, set a weight, ...) returns: setup-time or
//            event-time calls whose message names the task, the value and the levels known, so
//            it owns a string.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace itasc::runtime {

enum class StatusCode : std::uint8_t {
  Ok,                // a component call did what it was asked
  Working,           // Engine::update: the cycle ran, the application goes on
  Finished,          // Engine::update: the application reached its final state
  WrongSize,         // a vector handed over has the wrong length
  NotFinite,         // NaN or infinity in an input (measured state, setpoint, command)
  NotConfigured,     // used before start(), or without what it needs
  KinematicsFailed,  // forward kinematics or a Jacobian could not be computed
  Singular,          // a VKC or task Jacobian lost rank beyond what damping handles
  SolverFailed,      // the solver reported an error (its own status is in the reason)
  DriverFailed,      // the driver could not read or write (timeout, lost connection)
  Emergency,         // the application entered its emergency state
  InvalidArgument,   // a run-time change named something unknown or a value out of range
  InternalError,     // an invariant of the engine broke (a bug: please report it)
};

// "ok", "working", "wrong size", ...
std::string_view status_name(StatusCode code) noexcept;

struct [[nodiscard]] Status {
  StatusCode code = StatusCode::Ok;
  const char* reason = "";  // static text; "" when fine
  int index = -1;           // the offending entry (joint, output, task) when it helps, else -1

  // Go on: Ok or Working. (Finished is no failure but ends the loop: see failed().)
  bool ok() const noexcept { return code == StatusCode::Ok || code == StatusCode::Working; }
  // Something went wrong: neither ok() nor Finished.
  bool failed() const noexcept { return !ok() && code != StatusCode::Finished; }
};

[[nodiscard]] constexpr Status fail(StatusCode code, const char* reason, int index = -1) noexcept {
  return {code, reason, index};
}

// The result of a run-time change: Ok, or InvalidArgument (or the code of the component that
// refused) with a message naming the problem ("unknown task 'x'; did you mean 'y'?").
struct [[nodiscard]] Outcome {
  StatusCode code = StatusCode::Ok;
  std::string message;  // "" when Ok

  bool ok() const noexcept { return code == StatusCode::Ok; }
  static Outcome success() { return {}; }
  static Outcome failure(std::string message, StatusCode code = StatusCode::InvalidArgument) {
    return {code, std::move(message)};
  }
};

}  // namespace itasc::runtime
