#include "itasc/runtime/components.hpp"

#include <algorithm>
#include <cmath>

namespace itasc::runtime {

namespace {
bool all_finite(std::span<const double> v) noexcept {
  for (double x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}
}  // namespace

std::string_view status_name(StatusCode code) noexcept {
  switch (code) {
    case StatusCode::Ok:
      return "ok";
    case StatusCode::Working:
      return "working";
    case StatusCode::Finished:
      return "finished";
    case StatusCode::WrongSize:
      return "wrong size";
    case StatusCode::NotFinite:
      return "not finite";
    case StatusCode::NotConfigured:
      return "not configured";
    case StatusCode::KinematicsFailed:
      return "kinematics failed";
    case StatusCode::Singular:
      return "singular";
    case StatusCode::SolverFailed:
      return "solver failed";
    case StatusCode::DriverFailed:
      return "driver failed";
    case StatusCode::Emergency:
      return "emergency";
    case StatusCode::InvalidArgument:
      return "invalid argument";
    case StatusCode::InternalError:
      return "internal error";
  }
  return "?";
}

// ---------------------------------------------------------------------------------------------

NAxesGeneratorPos::NAxesGeneratorPos(std::vector<double> max_vel, std::vector<double> max_acc,
                                     std::vector<double> goal, bool relative)
    : max_vel_(std::move(max_vel)),
      max_acc_(std::move(max_acc)),
      goal_(std::move(goal)),
      relative_(relative) {
  const std::size_t n = max_vel_.size();
  has_goal_ = goal_.size() == n;
  goal_.resize(n, 0.0);
  from_.assign(n, 0.0);
  target_.assign(n, 0.0);
  pos_.assign(n, 0.0);
  vel_.assign(n, 0.0);
}

Status NAxesGeneratorPos::plan() noexcept {
  // s in [0, 1] moves along target - from; each axis i limits s' by vmax_i/|d_i| and s'' by
  // amax_i/|d_i|: the most limited axis sets the pace, so all arrive together, on a line.
  double sv = INFINITY, sa = INFINITY;
  for (std::size_t i = 0; i < pos_.size(); ++i) {
    const double d = std::abs(target_[i] - from_[i]);
    if (d <= 0.0) continue;
    sv = std::min(sv, max_vel_[i] / d);
    sa = std::min(sa, max_acc_[i] / d);
  }
  t_ = 0.0;
  if (!std::isfinite(sv)) {  // already there
    duration_ = 0.0;
    s_vel_ = s_acc_ = t_acc_ = 0.0;
    return {};
  }
  if (sv * sv / sa >= 1.0) {  // triangle: never reaches cruise velocity
    t_acc_ = std::sqrt(1.0 / sa);
    s_vel_ = sa * t_acc_;
    duration_ = 2.0 * t_acc_;
  } else {
    t_acc_ = sv / sa;
    s_vel_ = sv;
    duration_ = 1.0 / sv + t_acc_;
  }
  s_acc_ = sa;
  return {};
}

void NAxesGeneratorPos::sample() noexcept {
  double s = 1.0, ds = 0.0;
  if (t_ < duration_) {
    if (t_ < t_acc_) {
      s = 0.5 * s_acc_ * t_ * t_;
      ds = s_acc_ * t_;
    } else if (t_ <= duration_ - t_acc_) {
      s = 0.5 * s_acc_ * t_acc_ * t_acc_ + s_vel_ * (t_ - t_acc_);
      ds = s_vel_;
    } else {
      const double r = duration_ - t_;
      s = 1.0 - 0.5 * s_acc_ * r * r;
      ds = s_acc_ * r;
    }
  }
  for (std::size_t i = 0; i < pos_.size(); ++i) {
    const double d = target_[i] - from_[i];
    pos_[i] = from_[i] + s * d;
    vel_[i] = ds * d;
  }
  if (t_ >= duration_) {
    for (std::size_t i = 0; i < pos_.size(); ++i) {
      pos_[i] = target_[i];
      vel_[i] = 0.0;
    }
    finished_ = true;
  }
}

Status NAxesGeneratorPos::start(std::span<const double> current) noexcept {
  if (current.size() != pos_.size()) {
    return fail(StatusCode::WrongSize, "nAxesGeneratorPos: start position has the wrong size");
  }
  if (!all_finite(current))
    return fail(StatusCode::NotFinite, "nAxesGeneratorPos: start not finite");
  std::copy(current.begin(), current.end(), from_.begin());
  std::copy(current.begin(), current.end(), pos_.begin());
  std::fill(vel_.begin(), vel_.end(), 0.0);
  running_ = true;
  finished_ = false;
  if (!has_goal_) {  // nothing to go to yet: hold here until set_goal
    std::copy(from_.begin(), from_.end(), target_.begin());
    duration_ = t_ = 0.0;
    return {};
  }
  for (std::size_t i = 0; i < pos_.size(); ++i) {
    target_[i] = relative_ ? from_[i] + goal_[i] : goal_[i];
  }
  const Status r = plan();
  sample();
  return r;
}

void NAxesGeneratorPos::stop() noexcept {
  running_ = false;
  std::fill(vel_.begin(), vel_.end(), 0.0);
}

Status NAxesGeneratorPos::set_goal(std::span<const double> goal) noexcept {
  if (goal.size() != pos_.size()) {
    return fail(StatusCode::WrongSize, "nAxesGeneratorPos: goal has the wrong size");
  }
  if (!all_finite(goal)) return fail(StatusCode::NotFinite, "nAxesGeneratorPos: goal not finite");
  std::copy(goal.begin(), goal.end(), goal_.begin());
  has_goal_ = true;
  if (!running_) return {};
  // From the current setpoint, at rest: the feed-forward restarts from zero.
  std::copy(pos_.begin(), pos_.end(), from_.begin());
  for (std::size_t i = 0; i < pos_.size(); ++i) {
    target_[i] = relative_ ? from_[i] + goal_[i] : goal_[i];
  }
  finished_ = false;
  const Status r = plan();
  sample();
  return r;
}

Status NAxesGeneratorPos::step(double dt) noexcept {
  if (!running_) return {};
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    return fail(StatusCode::NotFinite, "nAxesGeneratorPos: time step must be positive");
  }
  t_ += dt;
  sample();
  return {};
}

// ---------------------------------------------------------------------------------------------

SimpleGenerator::SimpleGenerator(std::vector<double> setpoint)
    : pos_(std::move(setpoint)), vel_(pos_.size(), 0.0) {}

Status SimpleGenerator::start(std::span<const double> current) noexcept {
  if (current.size() != pos_.size()) {
    return fail(StatusCode::WrongSize, "SimpleGenerator6D: the task's outputs have the wrong size");
  }
  running_ = true;
  return {};
}

Status SimpleGenerator::set_goal(std::span<const double> goal) noexcept {
  if (goal.size() != pos_.size()) {
    return fail(StatusCode::WrongSize, "SimpleGenerator6D: setpoint has the wrong size");
  }
  if (!all_finite(goal))
    return fail(StatusCode::NotFinite, "SimpleGenerator6D: setpoint not finite");
  std::copy(goal.begin(), goal.end(), pos_.begin());
  return {};
}

// ---------------------------------------------------------------------------------------------

ProportionalFeedForward::ProportionalFeedForward(std::vector<double> k_p,
                                                 std::vector<double> weights,
                                                 std::vector<double> k_d)
    : k_p_(std::move(k_p)), w_(std::move(weights)), k_d_(std::move(k_d)) {
  w_.resize(k_p_.size(), 1.0);
  k_d_.resize(k_p_.size(), 0.0);
}

Status ProportionalFeedForward::compute(const CcInput& in, const CcOutput& out) noexcept {
  const std::size_t m = k_p_.size();
  if (in.y.size() != m || in.y_d.size() != m || in.ydot_ff.size() != m ||
      out.ydot_d.size() != m || out.error.size() != m || out.weights.size() != m ||
      (!in.ydot.empty() && in.ydot.size() != m)) {
    return fail(StatusCode::WrongSize,
                "constraint controller: outputs and setpoints differ in size");
  }
  for (std::size_t i = 0; i < m; ++i) {
    const double e = in.y_d[i] - in.y[i];
    const double dv = in.ydot.empty() ? 0.0 : in.ydot_ff[i] - in.ydot[i];
    out.error[i] = e;
    out.ydot_d[i] = in.ydot_ff[i] + k_p_[i] * e + k_d_[i] * dv;
    out.weights[i] = w_[i];
    if (!std::isfinite(out.ydot_d[i])) {
      return fail(StatusCode::NotFinite, "constraint controller: desired velocity not finite",
                  static_cast<int>(i));
    }
  }
  return {};
}

// ---------------------------------------------------------------------------------------------

JointLimitAvoidance::JointLimitAvoidance(std::vector<double> lower, std::vector<double> upper,
                                         double margin, double k_p)
    : lower_(std::move(lower)), upper_(std::move(upper)), margin_(margin), k_p_(k_p) {}

Status JointLimitAvoidance::compute(const CcInput& in, const CcOutput& out) noexcept {
  const std::size_t n = lower_.size();
  if (in.y.size() != n || out.ydot_d.size() != n || out.error.size() != n ||
      out.weights.size() != n) {
    return fail(StatusCode::WrongSize, "JointLimitAvoidance: joint vector has the wrong size");
  }
  for (std::size_t i = 0; i < n; ++i) {
    const double lo = lower_[i], hi = upper_[i], q = in.y[i];
    out.error[i] = 0.0;
    out.ydot_d[i] = 0.0;
    out.weights[i] = 0.0;
    if (!std::isfinite(lo) || !std::isfinite(hi) || hi <= lo) continue;
    // On a short joint the band takes at most a quarter of the range at each end.
    const double m = std::min(margin_, 0.25 * (hi - lo));
    double boundary = q, depth = 0.0;
    if (q < lo + m) {
      boundary = lo + m;
      depth = (lo + m - q) / m;
    } else if (q > hi - m) {
      boundary = hi - m;
      depth = (q - (hi - m)) / m;
    }
    if (depth <= 0.0) continue;
    depth = std::min(depth, 1.0);
    out.error[i] = boundary - q;
    out.ydot_d[i] = k_p_ * (boundary - q);
    out.weights[i] = depth * depth;
  }
  return {};
}

}  // namespace itasc::runtime
