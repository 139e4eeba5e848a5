#include "itasc/runtime/driver.hpp"

#include <algorithm>
#include <cmath>

#include "itasc/core/suggest.hpp"
#include "itasc/runtime/properties.hpp"

namespace itasc::runtime {

namespace {

// The robot joints of the driven robot, by name: (index into q, joint).
struct NamedJoint {
  int index = -1;
  const SceneJoint* joint = nullptr;
};

NamedJoint find_joint(const DriverContext& ctx, std::string_view name) {
  if (ctx.robot < 0 || static_cast<std::size_t>(ctx.robot) >= ctx.entities.size()) return {};
  const SceneEntity& e = ctx.entities[ctx.robot];
  for (std::size_t i = 0; i < e.joints.size(); ++i) {
    if (e.joints[i].name == name) return {e.offset + static_cast<int>(i), &e.joints[i]};
  }
  return {};
}

std::vector<std::string> joint_names_of(const DriverContext& ctx) {
  std::vector<std::string> out;
  if (ctx.robot < 0 || static_cast<std::size_t>(ctx.robot) >= ctx.entities.size()) return out;
  for (const SceneJoint& j : ctx.entities[ctx.robot].joints) out.push_back(j.name);
  return out;
}

}  // namespace

SimulationDriver::SimulationDriver(const DriverContext& context, Options options)
    : context_(&context), options_(std::move(options)) {
  dt_ = context.period > 0.0 ? context.period : 0.001;
  for (const SceneEntity& e : context.entities) {
    if (!e.robot) continue;
    for (const SceneJoint& j : e.joints) {
      q_.push_back(j.initial);
      lower_.push_back(j.lower);
      upper_.push_back(j.upper);
      vmax_.push_back(j.velocity_limit);
    }
  }
  for (const auto& [i, v] : options_.initial_positions) {
    if (i >= 0 && static_cast<std::size_t>(i) < q_.size()) q_[i] = v;
  }
  qdot_.assign(q_.size(), 0.0);
  grasp_failure_.reserve(160);
}

std::unique_ptr<Driver> SimulationDriver::make(const Config& config, const DriverContext& context) {
  Options o;
  o.period = config.given("period") ? config.real("period") : 0.0;
  o.grasp_distance = config.real("grasp_distance");
  if (const ConfigValue* v = config.find("initial_positions")) {
    for (std::size_t k = 0; k < v->texts.size() && k < v->reals.size(); ++k) {
      const NamedJoint j = find_joint(context, v->texts[k]);
      if (j.joint && v->reals[k] >= j.joint->lower && v->reals[k] <= j.joint->upper) {
        o.initial_positions.emplace_back(j.index, v->reals[k]);
      }
    }
  }
  return std::make_unique<SimulationDriver>(context, std::move(o));
}

void SimulationDriver::check(const Config& config, const DriverContext& context,
                             Diagnostics& diags) {
  // (ros, added) The simulation measures no poses: an External location needs its `initial`.
  for (const DriverContext::ExternalFrame& x : context.external_frames) {
    if (x.has_initial) continue;
    diags.error(x.path,
                "'" + x.entity + "' is located by " + (x.tf ? "TF '" : "topic '") + x.source +
                    "', which the simulation does not measure, and has no initial Frame",
                x.where, "give External{..., initial = Frame{...}}: the simulation keeps it there");
  }
  const ConfigValue* v = config.find("initial_positions");
  if (!v) return;
  const std::string robot =
      context.robot >= 0 && static_cast<std::size_t>(context.robot) < context.entities.size()
          ? context.entities[context.robot].name
          : std::string("the robot");
  for (std::size_t k = 0; k < v->texts.size() && k < v->reals.size(); ++k) {
    const NamedJoint j = find_joint(context, v->texts[k]);
    if (!j.joint) {
      diags.error(v->model_path, "no moving joint '" + v->texts[k] + "' in " + robot, v->where,
                  did_you_mean(v->texts[k], joint_names_of(context)));
      continue;
    }
    if (v->reals[k] < j.joint->lower || v->reals[k] > j.joint->upper) {
      diags.error(v->model_path,
                  "initial position " + std::to_string(v->reals[k]) + " of joint '" + v->texts[k] +
                      "' is outside its limits [" + std::to_string(j.joint->lower) + ", " +
                      std::to_string(j.joint->upper) + "]",
                  v->where);
    }
  }
}

bool SimulationDriver::open(Measured& first, Diagnostics& diags) {
  if (first.q.size() != q_.size() || first.qdot.size() != q_.size()) {
    diags.error(context_->path, "SimulationDriver: the measurement holds " +
                                    std::to_string(first.q.size()) + " joints, expected " +
                                    std::to_string(q_.size()));
    return false;
  }
  held_ = -1;
  const Status s = read(first);
  first.time = 0.0;
  return s.ok();
}

Status SimulationDriver::read(Measured& m) noexcept {
  if (m.q.size() != q_.size() || m.qdot.size() != q_.size()) {
    return fail(StatusCode::WrongSize, "SimulationDriver: joint vector has the wrong size");
  }
  std::copy(q_.begin(), q_.end(), m.q.begin());
  std::copy(qdot_.begin(), qdot_.end(), m.qdot.begin());
  // Objects are not measured: the engine's estimate moves what the gripper holds.
  std::fill(m.object_q_measured.begin(), m.object_q_measured.end(), std::uint8_t{0});
  std::fill(m.external_frames_valid.begin(), m.external_frames_valid.end(), std::uint8_t{0});
  for (std::size_t i = 0; i < m.grasped.size(); ++i) {
    m.grasped[i] = static_cast<int>(i) == held_ ? 1 : 0;
  }
  m.time += dt_;
  return {};
}

Status SimulationDriver::write(const Command& command, const DriverView&) noexcept {
  const std::span<const double> qdot = command.qdot;
  if (qdot.size() != q_.size()) {
    return fail(StatusCode::WrongSize, "SimulationDriver: command has the wrong size");
  }
  for (std::size_t i = 0; i < q_.size(); ++i) {
    if (!std::isfinite(qdot[i])) {
      std::fill(qdot_.begin(), qdot_.end(), 0.0);  // hold still rather than integrate garbage
      return fail(StatusCode::NotFinite, "SimulationDriver: joint velocity command not finite",
                  static_cast<int>(i));
    }
  }
  for (std::size_t i = 0; i < q_.size(); ++i) {
    double v = qdot[i];
    // A command at the limit up to rounding is not a clamp.
    if (std::abs(v) > vmax_[i] * (1.0 + 1e-9)) {
      v = std::clamp(v, -vmax_[i], vmax_[i]);
      ++velocity_clamps_;
    }
    double q = q_[i] + v * dt_;
    if (q > upper_[i] || q < lower_[i]) {
      q = std::clamp(q, lower_[i], upper_[i]);
      ++position_clamps_;
    }
    qdot_[i] = (q - q_[i]) / dt_;
    q_[i] = q;
  }
  return {};
}

void SimulationDriver::on_event(std::string_view event, const DriverView& view,
                                const EventSink& raise) {
  if (event == "e_release") {
    held_ = -1;
    raise("e_released");
    return;
  }
  if (event != "e_grasp") return;
  // Close the gripper on the nearest pair (a robot frame and a movable object frame of a task).
  const std::vector<GraspPair>& pairs = context_->grasp_pairs;
  double best = INFINITY;
  int best_pair = -1;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const GraspPair& p = pairs[i];
    if (p.tool_frame < 0 || p.object_frame < 0 ||
        static_cast<std::size_t>(std::max(p.tool_frame, p.object_frame)) >= view.frames.size()) {
      continue;
    }
    const double d =
        (view.frames[p.tool_frame].translation() - view.frames[p.object_frame].translation())
            .norm();
    if (d < best) {
      best = d;
      best_pair = static_cast<int>(i);
    }
  }
  held_ = -1;
  if (best_pair < 0 || !(best <= options_.grasp_distance)) {
    grasp_failure_ =
        "e_grasp at t=" + std::to_string(view.time) + " s: " +
        (best_pair < 0 ? std::string("no gripper frame and movable object frame share a task")
                       : "the nearest handle is " + std::to_string(best) +
                             " m away, more than grasp_distance " +
                             std::to_string(options_.grasp_distance) + " m");
    raise("e_grasp_failed");
    return;
  }
  grasp_failure_.clear();
  held_ = best_pair;
  raise("e_grasped");
}

void SimulationDriver::close() noexcept {
  std::fill(qdot_.begin(), qdot_.end(), 0.0);
  held_ = -1;
}

Status SimulationDriver::set_positions(std::span<const double> q) noexcept {
  if (q.size() != q_.size()) {
    return fail(StatusCode::WrongSize, "SimulationDriver: joint vector has the wrong size");
  }
  for (std::size_t i = 0; i < q_.size(); ++i) {
    if (!std::isfinite(q[i])) return fail(StatusCode::NotFinite, "SimulationDriver: q not finite");
    q_[i] = std::clamp(q[i], lower_[i], upper_[i]);
    qdot_[i] = 0.0;
  }
  return {};
}

}  // namespace itasc::runtime
