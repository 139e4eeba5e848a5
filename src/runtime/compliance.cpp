#include "itasc/runtime/compliance.hpp"

#include <algorithm>
#include <cmath>

namespace itasc::runtime {

namespace {

// Sizes of what the engine hands a wrench-taking controller (the force is empty when a caller
// of compute() has no wrench: then it is zero).
Status check_sizes(std::size_t m, const CcInput& in, const CcOutput& out) noexcept {
  if (in.y.size() != m || in.y_d.size() != m || in.ydot_ff.size() != m || out.ydot_d.size() != m ||
      out.error.size() != m || out.weights.size() != m ||
      (!in.force.empty() && in.force.size() != m)) {
    return fail(StatusCode::WrongSize,
                "constraint controller: outputs, setpoints and forces differ in size");
  }
  return {};
}

Status finite(const CcOutput& out, std::size_t i) noexcept {
  if (std::isfinite(out.ydot_d[i])) return {};
  return fail(StatusCode::NotFinite, "constraint controller: desired velocity not finite",
              static_cast<int>(i));
}

}  // namespace

ImpedanceController::ImpedanceController(std::vector<double> stiffness, std::vector<double> damping,
                                         std::vector<double> weights)
    : k_(std::move(stiffness)), d_(std::move(damping)), w_(std::move(weights)) {}

Status ImpedanceController::compute(const CcInput& in, const CcOutput& out) noexcept {
  const std::size_t m = k_.size();
  if (const Status s = check_sizes(m, in, out); !s.ok()) return s;
  for (std::size_t i = 0; i < m; ++i) {
    const double e = in.y_d[i] - in.y[i];
    const double f = in.force.empty() ? 0.0 : in.force[i];
    out.error[i] = e;
    out.ydot_d[i] = in.ydot_ff[i] + (k_[i] * e + f) / d_[i];
    out.weights[i] = w_[i];
    if (const Status s = finite(out, i); !s.ok()) return s;
  }
  return {};
}

AdmittanceController::AdmittanceController(std::vector<double> gain, std::vector<double> dead_band,
                                           std::vector<double> max_vel, std::vector<double> k_p,
                                           std::vector<double> weights, double idle_time,
                                           double period)
    : gain_(std::move(gain)),
      dead_band_(std::move(dead_band)),
      max_vel_(std::move(max_vel)),
      k_p_(std::move(k_p)),
      w_(std::move(weights)),
      idle_time_(idle_time),
      period_(period) {}

Status AdmittanceController::compute(const CcInput& in, const CcOutput& out) noexcept {
  const std::size_t m = gain_.size();
  if (const Status s = check_sizes(m, in, out); !s.ok()) return s;
  bool pushed = false;
  for (std::size_t i = 0; i < m; ++i) {
    const double e = in.y_d[i] - in.y[i];
    const double f = in.force.empty() ? 0.0 : in.force[i];
    // The part of the push beyond the dead band, in the push's direction.
    const double beyond = std::max(std::abs(f) - dead_band_[i], 0.0);
    pushed = pushed || (beyond > 0.0 && gain_[i] > 0.0);
    const double v = in.ydot_ff[i] + std::copysign(gain_[i] * beyond, f) + k_p_[i] * e;
    out.error[i] = e;
    out.ydot_d[i] = std::clamp(v, -max_vel_[i], max_vel_[i]);
    out.weights[i] = w_[i];
    if (const Status s = finite(out, i); !s.ok()) return s;
  }
  pushed_ = pushed_ || pushed;
  idle_ = pushed ? 0.0 : idle_ + period_;
  return {};
}

}  // namespace itasc::runtime
