// The computation components the registry deploys: setpoint generators, constraint controllers
// and the joint-limit avoidance task. Each is a value type sized at construction; the per-cycle
// methods are noexcept, allocate nothing and return a Status.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "itasc/runtime/status.hpp"

namespace itasc::runtime {

// ---------------------------------------------------------------------------------------------
// Setpoint generators: desired outputs y_d and their velocity (the CC's feed-forward).

class SetpointGenerator {
 public:
  virtual ~SetpointGenerator() = default;
  virtual std::size_t size() const noexcept = 0;
  // Begin producing setpoints from the task's current outputs `current` (so the first setpoint
  // is where the task is: no jump).
  virtual Status start(std::span<const double> current) noexcept = 0;
  // Hold the current setpoint, with zero velocity.
  virtual void stop() noexcept = 0;
  // A new goal while running (or before start); generators without goals ignore it.
  virtual Status set_goal(std::span<const double> goal) noexcept = 0;
  virtual Status step(double dt) noexcept = 0;
  virtual std::span<const double> position() const noexcept = 0;
  virtual std::span<const double> velocity() const noexcept = 0;
  virtual bool running() const noexcept = 0;
  // The goal is reached (a fixed setpoint is always "finished").
  virtual bool finished() const noexcept = 0;
};

// trajectory_generators::nAxesGeneratorPos: n axes moving together from the start to the goal
// on a straight line in output space, timed by one trapezoidal velocity profile chosen so that
// every axis respects its own maximum velocity and acceleration and all arrive at once.
class NAxesGeneratorPos final : public SetpointGenerator {
 public:
  // max_vel, max_acc: n positive values. `relative`: the goal is an offset from the start.
  NAxesGeneratorPos(std::vector<double> max_vel, std::vector<double> max_acc,
                    std::vector<double> goal = {}, bool relative = false);

  std::size_t size() const noexcept override { return pos_.size(); }
  Status start(std::span<const double> current) noexcept override;
  void stop() noexcept override;
  Status set_goal(std::span<const double> goal) noexcept override;
  Status step(double dt) noexcept override;
  std::span<const double> position() const noexcept override { return pos_; }
  std::span<const double> velocity() const noexcept override { return vel_; }
  bool running() const noexcept override { return running_; }
  bool finished() const noexcept override { return finished_; }

  bool relative() const noexcept { return relative_; }
  std::span<const double> goal() const noexcept { return goal_; }
  double duration() const noexcept { return duration_; }  // of the current profile
  double time() const noexcept { return t_; }             // since the profile began

 private:
  Status plan() noexcept;  // a profile from pos_ (at rest) to target_
  void sample() noexcept;

  std::vector<double> max_vel_, max_acc_;
  std::vector<double> goal_;    // as configured (absolute or relative)
  std::vector<double> from_;    // where the current profile began
  std::vector<double> target_;  // absolute end of the current profile
  std::vector<double> pos_, vel_;
  bool relative_ = false;
  bool has_goal_ = false;
  bool running_ = false;
  bool finished_ = false;
  double t_ = 0.0;
  double duration_ = 0.0;
  double s_acc_ = 0.0;  // acceleration of the path parameter s in [0, 1]
  double s_vel_ = 0.0;  // its cruise velocity
  double t_acc_ = 0.0;  // length of the acceleration phase
};

// trajectory_generators::SimpleGenerator6D: a fixed setpoint (n values, zero velocity).
class SimpleGenerator final : public SetpointGenerator {
 public:
  explicit SimpleGenerator(std::vector<double> setpoint);

  std::size_t size() const noexcept override { return pos_.size(); }
  Status start(std::span<const double> current) noexcept override;
  void stop() noexcept override { running_ = false; }
  Status set_goal(std::span<const double> goal) noexcept override;
  Status step(double) noexcept override { return {}; }
  std::span<const double> position() const noexcept override { return pos_; }
  std::span<const double> velocity() const noexcept override { return vel_; }
  bool running() const noexcept override { return running_; }
  bool finished() const noexcept override { return true; }

 private:
  std::vector<double> pos_, vel_;
  bool running_ = false;
};

// ---------------------------------------------------------------------------------------------
// Constraint controllers: desired output velocities from outputs, setpoints and feed-forward.

// When a task has converged (e_<task>_converged): feature-space tasks by the distance and
// rotation angle of o2 from its setpoint, joint-space tasks by the largest joint error.
struct ConvergenceTolerance {
  double position = 0.001;    // m
  double orientation = 0.01;  // rad
  double joint = 0.01;        // rad or m
};

struct CcInput {
  std::span<const double> y;        // current outputs (chi_f for a VKC task, q for joint tasks)
  std::span<const double> y_d;      // desired outputs (from the setpoint generator)
  std::span<const double> ydot_ff;  // feed-forward velocity
  std::span<const double> ydot;     // measured output velocity (may be empty)
  // (comanip, added) The external wrench on o2 as generalized forces on the outputs,
  // force = J_f^T w (N for a translation, N m for a rotation; w in world coordinates about o2's
  // origin, J_f the VKC's Jacobian in world coordinates): only for controllers whose type takes
  // a wrench (ComponentType::takes_wrench), else empty. Zero while the driver has none.
  std::span<const double> force = {};
};

struct CcOutput {
  std::span<double> ydot_d;   // desired output velocity, m entries
  std::span<double> error;    // y_d - y, m entries
  std::span<double> weights;  // per-output weights for this cycle (before the task's weight)
};

class ConstraintController {
 public:
  virtual ~ConstraintController() = default;
  virtual std::size_t outputs() const noexcept = 0;
  virtual Status compute(const CcInput& in, const CcOutput& out) noexcept = 0;
  // Where the outputs should be when no setpoint generator feeds the task (its rest setpoint).
  virtual bool has_own_setpoint() const noexcept { return false; }
  // Most rows are usually weightless (inactive); the engine then gives each row its own solver
  // block so that idle rows cost nothing.
  virtual bool sparse_rows() const noexcept { return false; }
  // (comanip) Whether the task is at rest in the controller's own sense too (an admittance
  // task: nobody has pushed it for its idle time); e_<task>_converged also waits for it.
  virtual bool settled() const noexcept { return true; }
};

// iTaSC::CC_sixDof_pff and iTaSC::CC_PDFJoints: ydot_d = ydot_ff + K_p (y_d - y) (+ K_d on the
// velocity error for the joint version), with constant per-output weights W.
class ProportionalFeedForward final : public ConstraintController {
 public:
  ProportionalFeedForward(std::vector<double> k_p, std::vector<double> weights,
                          std::vector<double> k_d = {});
  std::size_t outputs() const noexcept override { return k_p_.size(); }
  Status compute(const CcInput& in, const CcOutput& out) noexcept override;

  std::span<const double> k_p() const noexcept { return k_p_; }
  std::span<const double> weights() const noexcept { return w_; }

 private:
  std::vector<double> k_p_, w_, k_d_;
};

// itasc::JointLimitAvoidance: a joint-space task (C_q = I) that is inactive (weight 0) while a
// joint is farther than `margin` from its limits and, inside the margin, pushes it back with
// ydot_d = K_p (boundary - q) and a weight rising from 0 at the boundary to 1 at the limit.
// Joints without limits (continuous) never activate.
class JointLimitAvoidance final : public ConstraintController {
 public:
  JointLimitAvoidance(std::vector<double> lower, std::vector<double> upper, double margin,
                      double k_p);
  std::size_t outputs() const noexcept override { return lower_.size(); }
  Status compute(const CcInput& in, const CcOutput& out) noexcept override;
  bool has_own_setpoint() const noexcept override { return true; }
  bool sparse_rows() const noexcept override { return true; }

  double margin() const noexcept { return margin_; }

 private:
  std::vector<double> lower_, upper_;
  double margin_, k_p_;
};

}  // namespace itasc::runtime
