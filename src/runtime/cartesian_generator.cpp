// trajectory_generators::CartesianGeneratorPos: the generator and its registry entry.
#include "itasc/runtime/cartesian_generator.hpp"

#include <cmath>

#include "itasc/solver/solver.hpp"
#include "tracing_types.hpp"

namespace itasc::runtime {

CartesianGeneratorPos::CartesianGeneratorPos(kinematics::Vkc vkc, const CartesianLimits& limits,
                                             std::vector<double> goal)
    : vkc_(vkc), lim_(limits), goal_(std::move(goal)) {
  const auto n = static_cast<std::size_t>(vkc_.dof());
  has_goal_ = goal_.size() == n;
  goal_.resize(n, 0.0);
  chi_ = Eigen::VectorXd::Zero(vkc_.dof());
  jf_.setZero(6, vkc_.dof());
  h_.setZero(vkc_.dof(), 6);
  pos_.assign(n, 0.0);
  vel_.assign(n, 0.0);
}

Status CartesianGeneratorPos::start(std::span<const double> current) noexcept {
  if (current.size() != pos_.size()) {
    return fail(StatusCode::WrongSize, "CartesianGeneratorPos: the task's outputs differ in size");
  }
  for (std::size_t i = 0; i < pos_.size(); ++i) {
    if (!std::isfinite(current[i])) {
      return fail(StatusCode::NotFinite, "CartesianGeneratorPos: start not finite",
                  static_cast<int>(i));
    }
    chi_[static_cast<Eigen::Index>(i)] = current[i];
  }
  (void)vkc_.forward(chi_, pose_);  // chi_ has the chain's size: cannot fail
  running_ = true;
  return plan();
}

void CartesianGeneratorPos::stop() noexcept {
  running_ = false;
  std::fill(vel_.begin(), vel_.end(), 0.0);
}

Status CartesianGeneratorPos::set_goal(std::span<const double> goal) noexcept {
  if (goal.size() != goal_.size()) {
    return fail(StatusCode::WrongSize, "CartesianGeneratorPos: goal has the wrong size");
  }
  for (double g : goal) {
    if (!std::isfinite(g)) return fail(StatusCode::NotFinite, "CartesianGeneratorPos: goal not finite");
  }
  std::copy(goal.begin(), goal.end(), goal_.begin());
  has_goal_ = true;
  return running_ ? plan() : Status{};
}

Status CartesianGeneratorPos::plan() noexcept {
  from_ = pose_;
  t_ = 0.0;
  finished_ = false;
  if (!has_goal_) {
    to_ = from_;
  } else {
    Eigen::Map<const Eigen::VectorXd> g(goal_.data(), static_cast<Eigen::Index>(goal_.size()));
    (void)vkc_.forward(g, to_);
  }
  line_ = to_.translation() - from_.translation();
  const Eigen::AngleAxisd turn(from_.linear().transpose() * to_.linear());
  angle_ = turn.angle();
  axis_ = turn.axis();
  // The path parameter s in [0, 1]: s' bounded by the speed limits over the lengths to cover,
  // s'' by the acceleration limits.
  const double d = line_.norm();
  double sv = INFINITY, sa = INFINITY;
  if (d > 0.0) {
    sv = std::min(sv, lim_.velocity / d);
    sa = std::min(sa, lim_.acceleration / d);
  }
  if (angle_ > 0.0) {
    sv = std::min(sv, lim_.angular_velocity / angle_);
    sa = std::min(sa, lim_.angular_acceleration / angle_);
  }
  if (!std::isfinite(sv)) {  // there already
    duration_ = s_vel_ = s_acc_ = t_acc_ = 0.0;
  } else if (sv * sv / sa >= 1.0) {  // triangular: full speed never reached
    t_acc_ = std::sqrt(1.0 / sa);
    s_acc_ = sa;
    s_vel_ = sa * t_acc_;
    duration_ = 2.0 * t_acc_;
  } else {
    s_acc_ = sa;
    s_vel_ = sv;
    t_acc_ = sv / sa;
    duration_ = 2.0 * t_acc_ + (1.0 - sv * sv / sa) / sv;
  }
  return sample();
}

Status CartesianGeneratorPos::step(double dt) noexcept {
  if (!running_) return {};
  if (!(dt >= 0.0) || !std::isfinite(dt)) {
    return fail(StatusCode::InvalidArgument, "CartesianGeneratorPos: time step not finite");
  }
  t_ += dt;
  return sample();
}

Status CartesianGeneratorPos::sample() noexcept {
  double s = 1.0, sd = 0.0;
  if (t_ < duration_) {
    if (t_ < t_acc_) {
      s = 0.5 * s_acc_ * t_ * t_;
      sd = s_acc_ * t_;
    } else if (t_ > duration_ - t_acc_) {
      const double r = duration_ - t_;
      s = 1.0 - 0.5 * s_acc_ * r * r;
      sd = s_acc_ * r;
    } else {
      s = 0.5 * s_acc_ * t_acc_ * t_acc_ + s_vel_ * (t_ - t_acc_);
      sd = s_vel_;
    }
  }
  finished_ = t_ >= duration_;
  pose_.translation() = from_.translation() + s * line_;
  pose_.linear() = from_.linear() * Eigen::AngleAxisd(s * angle_, axis_).toRotationMatrix();
  const kinematics::VkcIkResult ik = vkc_.inverse(pose_, chi_);
  if (ik.status == kinematics::VkcStatus::NotFinite ||
      ik.status == kinematics::VkcStatus::WrongSize) {
    return fail(StatusCode::KinematicsFailed, "CartesianGeneratorPos: VKC inverse kinematics failed");
  }
  for (std::size_t i = 0; i < pos_.size(); ++i) pos_[i] = chi_[static_cast<Eigen::Index>(i)];
  if (sd == 0.0) {
    std::fill(vel_.begin(), vel_.end(), 0.0);
    return {};
  }
  // The path's twist in o1 coordinates (o2's origin, angular velocity), in feature velocities.
  Eigen::Matrix<double, 6, 1> twist;
  twist.head<3>() = sd * line_;
  twist.tail<3>() = sd * angle_ * (from_.linear() * axis_);
  (void)vkc_.jacobian(chi_, jf_);  // sized at construction
  if (!solver::pseudo_inverse(jf_, 1e-9, h_)) {
    return fail(StatusCode::Singular, "CartesianGeneratorPos: the SVD of J_f did not converge");
  }
  for (std::size_t i = 0; i < vel_.size(); ++i) {
    vel_[i] = h_.row(static_cast<Eigen::Index>(i)).dot(twist);
  }
  return {};
}

// ---------------------------------------------------------------------------------------------

namespace {
using V = ValueType;
}

ComponentType cartesian_generator_type() {
  ComponentType t{
      "trajectory_generators::CartesianGeneratorPos",
      model::ComponentKind::SetpointGenerator,
      "point-to-point motion of o2 relative to o1: a straight line in position, a slerp in "
      "orientation, within velocity and acceleration limits (feature-space tasks)",
      {PropertySpec("max_vel", V::Real)
           .needed()
           .at_least(1e-9)
           .described("speed limit of o2's origin along the line (m/s)"),
       PropertySpec("max_acc", V::Real)
           .needed()
           .at_least(1e-9)
           .described("acceleration limit along the line (m/s^2)"),
       PropertySpec("max_rot_vel", V::Real)
           .needed()
           .at_least(1e-9)
           .described("angular speed limit of the slerp (rad/s)"),
       PropertySpec("max_rot_acc", V::Real)
           .needed()
           .at_least(1e-9)
           .described("angular acceleration limit (rad/s^2)"),
       PropertySpec("target", V::RealArray)
           .no_default()
           .sized(ArraySize::by("n_outputs"))
           .described("the goal pose, written as the task's feature coordinates (the VKC makes "
                      "it a pose; the path between is Cartesian)")}};
  t.make_generator = [](const Config& c,
                        const DeployContext& ctx) -> std::unique_ptr<SetpointGenerator> {
    Diagnostics local;
    Diagnostics& diags = ctx.diags != nullptr ? *ctx.diags : local;
    if (ctx.vkc == nullptr) {
      diags.error(ctx.path + ".task",
                  "trajectory_generators::CartesianGeneratorPos moves o2 relative to o1, but the "
                  "task it feeds has no VKC (a joint-space task)",
                  ctx.where, "use trajectory_generators::nAxesGeneratorPos for joint-space tasks");
      return nullptr;
    }
    if (ctx.vkc->dof() > solver::kPinvMaxCols) {
      diags.error(ctx.path + ".task",
                  "trajectory_generators::CartesianGeneratorPos handles VKCs of at most " +
                      std::to_string(solver::kPinvMaxCols) + " feature coordinates; the task has " +
                      std::to_string(ctx.vkc->dof()),
                  ctx.where);
      return nullptr;
    }
    CartesianLimits lim;
    lim.velocity = c.real("max_vel");
    lim.acceleration = c.real("max_acc");
    lim.angular_velocity = c.real("max_rot_vel");
    lim.angular_acceleration = c.real("max_rot_acc");
    const std::span<const double> target = c.reals("target");
    return std::make_unique<CartesianGeneratorPos>(*ctx.vkc, lim,
                                                   std::vector<double>(target.begin(), target.end()));
  };
  return t;
}

}  // namespace itasc::runtime
