#include "itasc/runtime/driver.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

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
  // (comanip) The scripted person (check() has reported what is wrong with it).
  if (config.given("wrench_frame")) {
    const std::string& f = config.text("wrench_frame");
    const auto& wf = context.wrench_frames;
    const auto it = std::find(wf.begin(), wf.end(), f);
    if (it != wf.end()) o.wrench_frame = static_cast<int>(it - wf.begin());
  }
  if (const ConfigValue* v = config.find("wrench_profile")) {
    if (v->reals.size() % 8 == 0) o.wrench_profile = v->reals;
  }
  o.wrench_ramp = config.real("wrench_ramp");
  if (config.given("wrench_start_event")) o.wrench_start_event = config.text("wrench_start_event");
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
  // (comanip) The scripted person pushes a frame whose wrench a task takes.
  const ConfigValue* profile = config.find("wrench_profile");
  const ConfigValue* frame = config.find("wrench_frame");
  if (profile && !profile->reals.empty()) {
    if (profile->reals.size() % 8 != 0) {
      diags.error(profile->model_path,
                  "wrench_profile holds " + std::to_string(profile->reals.size()) +
                      " numbers, expected a multiple of 8 (start, end, fx, fy, fz, mx, my, mz per "
                      "push)",
                  profile->where);
    } else {
      for (std::size_t k = 0; k < profile->reals.size(); k += 8) {
        if (profile->reals[k + 1] < profile->reals[k]) {
          diags.error(profile->model_path,
                      "push " + std::to_string(k / 8 + 1) + " of wrench_profile ends (" +
                          std::to_string(profile->reals[k + 1]) + " s) before it starts (" +
                          std::to_string(profile->reals[k]) + " s)",
                      profile->where);
        }
      }
    }
    if (!frame) {
      diags.error(profile->model_path, "wrench_profile is given without wrench_frame",
                  profile->where,
                  context.wrench_frames.empty()
                      ? std::string("no task of the model takes a wrench (an impedance or "
                                    "admittance controller)")
                      : "add wrench_frame = \"" + context.wrench_frames.front() + "\"");
    }
  }
  if (frame) {
    const std::string& f = frame->text;
    const auto& wf = context.wrench_frames;
    if (std::find(wf.begin(), wf.end(), f) == wf.end()) {
      diags.error(frame->model_path,
                  "no task takes a wrench on frame '" + f + "'" +
                      (wf.empty() ? std::string(": no task's controller yields to a wrench")
                                  : std::string()),
                  frame->where,
                  wf.empty()
                      ? std::string("a task with an impedance or admittance controller takes "
                                    "the wrench on its o2")
                      : did_you_mean(f, wf));
    }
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
  holding_.assign(context_->grasp_pairs.size(), 0);
  clock_ = 0.0;
  profile_t0_ = 0.0;
  profile_started_ = options_.wrench_start_event.empty();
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
    m.grasped[i] = i < holding_.size() ? holding_[i] : 0;
  }
  // (comanip) The scripted person's push, where the profile has one.
  std::fill(m.wrenches_valid.begin(), m.wrenches_valid.end(), std::uint8_t{0});
  const auto k = static_cast<std::size_t>(options_.wrench_frame);
  if (options_.wrench_frame >= 0 && k < m.wrenches.size() && k < m.wrenches_valid.size()) {
    m.wrenches[k] = profile_started_ ? scripted_wrench(clock_ - profile_t0_) : Wrench::Zero();
    m.wrenches_valid[k] = 1;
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
  clock_ += dt_;
  return {};
}

Wrench SimulationDriver::scripted_wrench(double t) const noexcept {
  Wrench w = Wrench::Zero();
  const std::vector<double>& p = options_.wrench_profile;
  for (std::size_t k = 0; k + 8 <= p.size(); k += 8) {
    const double t0 = p[k], t1 = p[k + 1];
    if (!(t > t0 && t < t1)) continue;
    // Half-cosine ramps at both ends, each at most half the push.
    const double ramp = std::min(options_.wrench_ramp, 0.5 * (t1 - t0));
    const double edge = std::min(t - t0, t1 - t);
    const double s =
        ramp > 0.0 && edge < ramp ? 0.5 - 0.5 * std::cos(std::numbers::pi * edge / ramp) : 1.0;
    for (int i = 0; i < 6; ++i) w[i] += s * p[k + 2 + static_cast<std::size_t>(i)];
  }
  return w;
}

void SimulationDriver::on_event(std::string_view event, const DriverView& view,
                                const EventSink& raise_event) {
  // (comanip) The scripted person's clock starts with its event, from a statechart or the
  // driver's own answer (e_grasped).
  const EventSink raise = [&](std::string_view e) {
    if (!profile_started_ && e == options_.wrench_start_event) {
      profile_started_ = true;
      profile_t0_ = clock_;
    }
    raise_event(e);
  };
  if (!profile_started_ && event == options_.wrench_start_event) {
    profile_started_ = true;
    profile_t0_ = clock_;
  }
  if (event == "e_release") {
    held_ = -1;
    std::fill(holding_.begin(), holding_.end(), std::uint8_t{0});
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
  std::fill(holding_.begin(), holding_.end(), std::uint8_t{0});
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
  // (comanip) Every other gripper closes too on its own nearest pair within reach (two hands
  // on one tray).
  holding_.assign(pairs.size(), 0);
  holding_[static_cast<std::size_t>(best_pair)] = 1;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const GraspPair& p = pairs[i];
    if (p.tool_frame == pairs[best_pair].tool_frame || p.tool_frame < 0 || p.object_frame < 0 ||
        static_cast<std::size_t>(std::max(p.tool_frame, p.object_frame)) >= view.frames.size()) {
      continue;
    }
    const auto distance = [&](const GraspPair& g) {
      return (view.frames[g.tool_frame].translation() - view.frames[g.object_frame].translation())
          .norm();
    };
    bool nearest = distance(p) <= options_.grasp_distance;
    for (std::size_t j = 0; nearest && j < pairs.size(); ++j) {
      if (j == i || pairs[j].tool_frame != p.tool_frame || pairs[j].object_frame < 0 ||
          static_cast<std::size_t>(pairs[j].object_frame) >= view.frames.size()) {
        continue;
      }
      nearest = distance(pairs[j]) > distance(p) || (distance(pairs[j]) == distance(p) && j > i);
    }
    if (nearest) holding_[i] = 1;
  }
  raise("e_grasped");
}

void SimulationDriver::close() noexcept {
  std::fill(qdot_.begin(), qdot_.end(), 0.0);
  held_ = -1;
  std::fill(holding_.begin(), holding_.end(), std::uint8_t{0});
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
