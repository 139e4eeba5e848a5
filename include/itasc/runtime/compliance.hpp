// Constraint controllers that yield to an external wrench on the task frame o2 (CcInput::force,
// the wrench mapped onto the feature coordinates by J_f^T). Both are velocity-resolved: they
// ask for a feature velocity, which the solver turns into joint velocities as for any task.
//
//   itasc::CC_impedance   a spring and a damper per feature coordinate around the setpoint:
//                         D (ydot - ydot_ff) = K (y_d - y) + force, so a constant push moves the
//                         coordinate by force / K from the setpoint (time constant D / K), and
//                         it returns when the push ends. Without a push: P + feed-forward with
//                         gain K / D.
//   itasc::CC_admittance  the coordinate moves with the push: ydot = gain * (|force| - dead_band)
//                         in the push's direction, within +-max_vel; inside the dead band it
//                         holds still (plus feed-forward and an optional Kp towards the
//                         setpoint). Its task converges once it was pushed and then no output
//                         was pushed beyond its dead band for `idle_time` (the person let go).
#pragma once

#include <vector>

#include "itasc/runtime/components.hpp"

namespace itasc::runtime {

class ImpedanceController final : public ConstraintController {
 public:
  // stiffness K > 0 (N/m or N m/rad), damping D > 0 (N s/m or N m s/rad), weights W >= 0: one
  // value per output each.
  ImpedanceController(std::vector<double> stiffness, std::vector<double> damping,
                      std::vector<double> weights);
  std::size_t outputs() const noexcept override { return k_.size(); }
  Status compute(const CcInput& in, const CcOutput& out) noexcept override;

 private:
  std::vector<double> k_, d_, w_;
};

class AdmittanceController final : public ConstraintController {
 public:
  // gain >= 0 ((m/s)/N or (rad/s)/(N m)), dead_band >= 0 (N or N m), max_vel > 0, k_p >= 0
  // (1/s), weights W >= 0: one value per output each; idle_time (s) and the period (s) it is
  // counted in.
  AdmittanceController(std::vector<double> gain, std::vector<double> dead_band,
                       std::vector<double> max_vel, std::vector<double> k_p,
                       std::vector<double> weights, double idle_time = 0.0, double period = 0.001);
  std::size_t outputs() const noexcept override { return gain_.size(); }
  Status compute(const CcInput& in, const CcOutput& out) noexcept override;
  // Pushed once, and no push beyond the dead band since for idle_time.
  bool settled() const noexcept override { return pushed_ && idle_ >= idle_time_; }
  double idle() const noexcept { return idle_; }  // s since the last push beyond the dead band

 private:
  std::vector<double> gain_, dead_band_, max_vel_, k_p_, w_;
  double idle_time_, period_;
  double idle_ = 0.0;
  bool pushed_ = false;
};

}  // namespace itasc::runtime
