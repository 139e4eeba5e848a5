// itasc::RosDriver: the engine's Driver interface over RosLink (the C++17 ROS side).
#include "itasc/drivers/ros.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>

#include "itasc/model/model.hpp"
#include "itasc/runtime/engine.hpp"
#include "itasc/solver/solver.hpp"
#include "ros_link.hpp"

namespace itasc::drivers {

using runtime::Command;
using runtime::DriverView;
using runtime::Measured;
using runtime::Status;
using runtime::StatusCode;

struct RosDriver::Impl {
  std::string path;
  std::size_t joints = 0;
  std::size_t externals = 0;
  std::vector<std::string> joint_names;
  std::vector<runtime::GraspPair> grasp_pairs;
  std::vector<std::uint8_t> grasped;  // per grasp pair: 1 while e_grasp holds it
  std::vector<std::pair<std::string, std::string>> active;  // chart -> active leaf
  std::unique_ptr<detail::RosLink> link;
};

std::vector<std::string> ros_joint_names(const runtime::DriverContext& context) {
  // The engine's names are "<entity>.<joint>"; a robot's messages use the URDF's.
  std::vector<std::string> names = context.joint_names;
  for (const runtime::SceneEntity& e : context.entities) {
    if (!e.robot) continue;
    for (std::size_t k = 0; k < e.joints.size(); ++k) {
      const std::size_t i = static_cast<std::size_t>(e.offset) + k;
      if (i < names.size()) names[i] = e.joints[k].name;
    }
  }
  return names;
}

namespace {
detail::LinkSetup link_setup(RosDriverOptions options, const runtime::DriverContext& context) {
  detail::LinkSetup s;
  s.options = std::move(options);
  s.joints = ros_joint_names(context);
  s.frames = context.frames;
  if (s.options.tf_root_links) {
    for (const runtime::SceneEntity& e : context.entities)
      if (e.robot && !e.root_link.empty()) s.roots.push_back({e.root_link, e.location});
  }
  for (const runtime::DriverContext::ExternalFrame& x : context.external_frames)
    s.externals.push_back({x.entity, x.path, x.tf, x.source});
  // The engine's tasks are the model's, in order; its solver levels its distinct priorities,
  // most important first.
  if (context.model != nullptr) {
    for (const model::Task& t : context.model->tasks) s.tasks.push_back(t.name);
    for (const model::TaskSetting& t : context.model->task_settings) s.levels.push_back(t.priority);
    std::sort(s.levels.begin(), s.levels.end());
    s.levels.erase(std::unique(s.levels.begin(), s.levels.end()), s.levels.end());
  }
  return s;
}

Status status(const detail::LinkStatus& s) {
  switch (s.code) {
    case detail::LinkCode::Ok:
      return {StatusCode::Ok, "", -1};
    case detail::LinkCode::Failed:
      return {StatusCode::DriverFailed, s.reason, s.index};
    case detail::LinkCode::NotOpen:
      return {StatusCode::NotConfigured, s.reason, s.index};
    case detail::LinkCode::WrongSize:
      return {StatusCode::WrongSize, s.reason, s.index};
    case detail::LinkCode::NotFinite:
      return {StatusCode::NotFinite, s.reason, s.index};
  }
  return {StatusCode::DriverFailed, "unknown link status", -1};
}
}  // namespace

RosDriver::RosDriver(RosDriverOptions options, const runtime::DriverContext& context)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = context.path;
  impl_->joints = context.joint_names.size();
  impl_->externals = context.external_frames.size();
  impl_->joint_names = ros_joint_names(context);
  impl_->grasp_pairs = context.grasp_pairs;
  impl_->grasped.assign(context.grasp_pairs.size(), 0);
  impl_->link = std::make_unique<detail::RosLink>(link_setup(std::move(options), context));
}

RosDriver::~RosDriver() { close(); }

const RosDriverOptions& RosDriver::options() const noexcept { return impl_->link->options(); }
double RosDriver::period() const noexcept { return impl_->link->options().period; }
std::vector<double> RosDriver::latencies() const { return impl_->link->latencies(); }

bool RosDriver::open(Measured& first, Diagnostics& diags) {
  const std::size_t n = impl_->joints;
  if (first.q.size() != n || first.qdot.size() != n) {
    diags.error(impl_->path, "RosDriver::open: measured.q has " + std::to_string(first.q.size()) +
                                 " entries, expected " + std::to_string(n) +
                                 " (size it with Engine::make_measured())");
    return false;
  }
  std::string error, help, property;
  if (!impl_->link->open(first.q.data(), first.qdot.data(), error, help, property)) {
    diags.error(property.empty() ? impl_->path : impl_->path + "." + property, error, {}, help);
    return false;
  }
  first.time = 0.0;
  // The robot where the application expects it?
  const RosDriverOptions& o = impl_->link->options();
  bool bad = false;
  std::string off;
  int n_off = 0;
  for (const auto& [name, expected] : o.initial_positions) {
    const auto it = std::find(impl_->joint_names.begin(), impl_->joint_names.end(), name);
    if (it == impl_->joint_names.end()) {
      diags.error(impl_->path + ".initial_positions", "'" + name + "' is no joint of the robots");
      bad = true;
      continue;
    }
    const double at = first.q[static_cast<std::size_t>(it - impl_->joint_names.begin())];
    if (std::abs(at - expected) > o.initial_tolerance) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "%s'%s' at %.4g (expected %.4g)", n_off ? ", " : "",
                    name.c_str(), at, expected);
      if (n_off++ < 4) off += buf;
    }
  }
  if (n_off > 0) {
    char tol[32];
    std::snprintf(tol, sizeof tol, "%g", o.initial_tolerance);
    diags.error(impl_->path + ".initial_positions",
                "the robot is not where the application starts: " + std::to_string(n_off) +
                    " joint" + (n_off == 1 ? "" : "s") + " farther than " + tol +
                    " from initial_positions: " + off + (n_off > 4 ? ", ..." : ""),
                {},
                "move the robot there first, or leave initial_positions out of the driver file");
    bad = true;
  }
  if (bad) {
    impl_->link->close();
    return false;
  }
  // The objects' joints are not measured over ROS: the engine keeps its own estimate of those.
  std::fill(first.object_q_measured.begin(), first.object_q_measured.end(), 0);
  // The External locations: each has a pose once open succeeded.
  if (first.external_frames.size() != impl_->externals ||
      first.external_frames_valid.size() != impl_->externals) {
    diags.error(impl_->path, "RosDriver::open: measured.external_frames has " +
                                 std::to_string(first.external_frames.size()) +
                                 " entries, expected " + std::to_string(impl_->externals) +
                                 " (size it with Engine::make_measured())");
    impl_->link->close();
    return false;
  }
  impl_->link->external_poses(first.external_frames.data(), first.external_frames_valid.data());
  return true;
}

Status RosDriver::read(Measured& measured) noexcept {
  if (measured.q.size() != impl_->joints || measured.qdot.size() != impl_->joints)
    return {StatusCode::WrongSize, "measured.q/qdot not sized by Engine::make_measured()", -1};
  if (measured.grasped.size() == impl_->grasped.size())
    std::copy(impl_->grasped.begin(), impl_->grasped.end(), measured.grasped.begin());
  const bool poses = measured.external_frames.size() == impl_->externals &&
                     measured.external_frames_valid.size() == impl_->externals;
  if (!poses)
    return {StatusCode::WrongSize, "measured.external_frames not sized by Engine::make_measured()",
            -1};
  return status(impl_->link->read(measured.q.data(), measured.qdot.data(), measured.time,
                                  measured.external_frames.data(),
                                  measured.external_frames_valid.data()));
}

namespace {
// This period's task errors and solver status into the link's preallocated sample.
void sample_diagnostics(const runtime::Engine& engine, detail::DiagnosticsSample& s) noexcept {
  s.time = engine.time();
  s.n_tasks = std::min(s.tasks.size(), engine.task_count());
  for (std::size_t i = 0; i < s.n_tasks; ++i) {
    const runtime::TaskView v = engine.task(i);
    detail::DiagnosticsSample::Task& t = s.tasks[i];
    t.enabled = v.enabled;
    t.feature_space = v.feature_space;
    t.priority = v.priority;
    t.weight = v.weight;
    t.position_error = v.position_error;
    t.orientation_error = v.orientation_error;
    t.distance = v.distance;
    t.angle = v.angle;
    t.n_error = std::min(v.error.size(), detail::DiagnosticsSample::kMaxErrors);
    std::copy_n(v.error.begin(), t.n_error, t.errors);
  }
  const solver::Solver& solver = engine.solver();
  s.solver = solver.type();
  const solver::Report& r = solver.report();
  s.n_levels = std::min(s.levels.size(), r.levels.size());
  for (std::size_t k = 0; k < s.n_levels; ++k) {
    const solver::LevelReport& l = r.levels[k];
    detail::DiagnosticsSample::Level& out = s.levels[k];
    out.ok = l.code == solver::StatusCode::Ok;
    out.status = solver::to_string(l.code);
    out.residual_norm = l.residual_norm;
    out.residual_norm_before = l.residual_norm_before;
    out.damping = l.damping;
    out.dof_available = l.dof_available;
    out.iterations = l.iterations;
  }
}
}  // namespace

Status RosDriver::write(const Command& command, const DriverView& view) noexcept {
  if (view.engine != nullptr) {
    if (detail::DiagnosticsSample* s = impl_->link->begin_diagnostics()) {
      sample_diagnostics(*view.engine, *s);
      impl_->link->commit_diagnostics();
    }
  }
  return status(impl_->link->write(command.qdot.data(), command.qdot.size(), view.frames.data(),
                                   view.frames.size()));
}

void RosDriver::on_event(std::string_view event, const DriverView& view,
                         const runtime::EventSink& raise) {
  impl_->link->publish_text(std::string(event));
  if (event == "e_grasp") {
    // Grasping over ROS means being close enough; closing the gripper is the robot's business
    // (it sees e_grasp on the events-out topic).
    double best = std::numeric_limits<double>::infinity();
    std::size_t nearest = 0;
    for (std::size_t i = 0; i < impl_->grasp_pairs.size(); ++i) {
      const runtime::GraspPair& g = impl_->grasp_pairs[i];
      if (g.tool_frame < 0 || g.object_frame < 0 ||
          static_cast<std::size_t>(std::max(g.tool_frame, g.object_frame)) >= view.frames.size())
        continue;
      const auto t = static_cast<std::size_t>(g.tool_frame);
      const auto o = static_cast<std::size_t>(g.object_frame);
      const double d = (view.frames[t].translation() - view.frames[o].translation()).norm();
      if (d < best) best = d, nearest = i;
    }
    if (best <= impl_->link->options().grasp_distance) {
      impl_->grasped[nearest] = 1;  // the engine moves the held object with the gripper
      raise("e_grasped");
    } else {
      raise("e_grasp_failed");
    }
  } else if (event == "e_release") {
    std::fill(impl_->grasped.begin(), impl_->grasped.end(), 0);
    raise("e_released");
  }
}

void RosDriver::poll_events(const runtime::EventSink& raise) {
  std::vector<std::string> pending;
  impl_->link->take_events(pending);
  for (const std::string& e : pending) raise(e);
}

void RosDriver::on_transition(std::string_view chart, std::string_view from, std::string_view to) {
  using Text = detail::RosLink::Text;
  impl_->link->publish_text(std::string(chart) + ": " +
                                std::string(from.empty() ? "(start)" : from) + " -> " +
                                std::string(to),
                            Text::Transition);
  auto it = std::find_if(impl_->active.begin(), impl_->active.end(),
                         [&](const auto& a) { return a.first == chart; });
  if (it == impl_->active.end()) {
    impl_->active.emplace_back(std::string(chart), std::string(to));
  } else {
    it->second = std::string(to);
  }
  std::string state;
  for (const auto& [c, leaf] : impl_->active)
    state += (state.empty() ? "" : "; ") + c + ": " + leaf;
  impl_->link->publish_text(state, Text::State);
}

void RosDriver::publish_text(std::string_view text) {
  impl_->link->publish_text(std::string(text));
}

void RosDriver::close() noexcept { impl_->link->close(); }

}  // namespace itasc::drivers
