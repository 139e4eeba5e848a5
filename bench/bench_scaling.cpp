// How the cost grows with the robot: synthetic trees of 7, 14, 28, 56 and 112 joints (a torso
// with arms, bench/synthetic.hpp) with 2, 4 and 6 priority levels of one 6-row task each plus
// the joint-limit bounds, for WDLS and HQP.
//   Scaling/<solver>/L<levels>/n<joints>/solve  the solver alone on the problem such a cycle
//       builds: each level's A = the world Jacobian of its frame (ours, at 16 configurations near
//       the initial one), ydot drawn once, q̇ bounds from set_joint_bounds with the engine's
//       defaults (margin 0.01, gain 0.5, dt 1 ms; WDLS ignores them, as documented).
//   Scaling/<solver>/L<levels>/n<joints>/cycle  one period of `itasc run` on the generated
//       application (driver read, Engine::update, driver write), as DrawerCycle/itasc.
// Before timing: the application loads and checks without a diagnostic, deploys and starts, and
// its first cycle is Ok. The counter not_ok counts solves (cycles) whose status was not Ok; the
// program's scaling table (main.cpp) prints the medians, the fitted growth exponents and whether
// the 112-joint 6-level HQP cycle stays under 1 ms.
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "itasc/core/diagnostic.hpp"
#include "itasc/kinematics/model.hpp"
#include "itasc/model/model.hpp"
#include "itasc/runtime/driver.hpp"
#include "itasc/runtime/engine.hpp"
#include "itasc/solver/problem.hpp"
#include "itasc/solver/solver.hpp"
#include "synthetic.hpp"

namespace {

namespace rt = itasc::runtime;
namespace kin = itasc::kinematics;
namespace sv = itasc::solver;
using itasc::bench::synthetic_joints;

constexpr int kArms[] = {1, 2, 4, 8, 16};
constexpr int kLevels[] = {2, 4, 6};
constexpr int kVariants = 16;
constexpr int kRestartEvery = 2000;

// ---- the solver alone -----------------------------------------------------------------------
struct SolveCase {
  sv::ProblemLayout layout;
  std::vector<sv::Problem> problems;
  SolveCase(int arms, int levels) : layout(synthetic_joints(arms), levels) {
    itasc::Diagnostics diags;
    const auto model = kin::load_urdf_string(itasc::bench::synthetic_urdf(arms), diags);
    if (!model) std::abort();
    const int n = model->nq();
    std::vector<int> block, frame;
    for (int l = 0; l < levels; ++l) {
      block.push_back(layout.add_block("t" + std::to_string(l), l, 6, sv::RowKind::Equality));
      frame.push_back(*model->frame_index(itasc::bench::synthetic_level_frame(l, arms)));
    }
    sv::JointLimits lim;
    lim.q_min = model->lower_limits();
    lim.q_max = model->upper_limits();
    lim.qdot_max = model->velocity_limits();
    lim.margin = 0.01;
    lim.gain = 0.5;
    kin::Data data(*model);
    std::mt19937 rng(static_cast<unsigned>(n * 10 + levels));
    std::normal_distribution<double> N(0.0, 1.0);
    Eigen::VectorXd ydot0(6 * levels);
    for (int i = 0; i < ydot0.size(); ++i) ydot0[i] = 0.1 * N(rng);
    Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, n);
    Eigen::Isometry3d pose;
    for (int v = 0; v < kVariants; ++v) {
      Eigen::VectorXd q = model->initial_configuration();
      for (int i = 0; i < n; ++i) q[i] += 0.02 * N(rng);
      sv::Problem p(layout);
      for (int l = 0; l < levels; ++l) {
        if (!kin::frame_pose_jacobian(*model, data, q, frame[static_cast<std::size_t>(l)], pose, J)
                 .ok())
          std::abort();
        p.A(block[static_cast<std::size_t>(l)]) = J;
        p.ydot(block[static_cast<std::size_t>(l)]) = ydot0.segment(6 * l, 6);
      }
      if (!sv::set_joint_bounds(p, q, lim, 0.001).ok()) std::abort();
      problems.push_back(std::move(p));
    }
  }
};

void ScalingSolve(benchmark::State& state, int arms, int levels, bool hqp) {
  const SolveCase c(arms, levels);
  std::unique_ptr<sv::Solver> solver;
  if (hqp)
    solver = std::make_unique<sv::HqpSolver>(c.layout);
  else
    solver = std::make_unique<sv::WdlsSolver>(c.layout);
  Eigen::VectorXd qdot(c.layout.joints());
  std::size_t i = 0;
  long not_ok = 0;
  for (auto _ : state) {
    const sv::Status s = solver->solve(c.problems[i++ % kVariants], qdot);
    not_ok += s.ok() ? 0 : 1;
    benchmark::DoNotOptimize(qdot.data());
  }
  state.counters["not_ok"] = static_cast<double>(not_ok);
  state.counters["joints"] = c.layout.joints();
}

// ---- one engine cycle -----------------------------------------------------------------------
struct EngineCase {
  itasc::model::Model model;
  std::unique_ptr<rt::Engine> engine;
  std::unique_ptr<rt::Driver> driver;
  rt::Measured measured;
  rt::Command command;
  std::vector<double> q0;
  int levels = 0;
  std::string error;  // why the case cannot run ("" when it can)

  static std::unique_ptr<EngineCase> make(const std::string& app, int levels) {
    auto c = std::make_unique<EngineCase>();
    c->levels = levels;
    itasc::Diagnostics diags;
    static const itasc::model::Catalog catalog = rt::runtime_catalog();
    itasc::model::LoadOptions lo;
    lo.catalog = &catalog;
    auto m = itasc::model::load_and_check(app, lo, diags);
    if (!m || diags.has_errors()) {
      c->error = "the application does not check: " + itasc::bench::errors_of(diags);
      return c;
    }
    c->model = std::move(*m);
    rt::DeployOptions o;
    o.load_statecharts = false;
    c->engine = rt::Engine::deploy(c->model, o, diags);
    if (!c->engine) {
      c->error = "deploy failed: " + itasc::bench::errors_of(diags);
      return c;
    }
    c->driver = rt::make_driver(*c->engine, diags);
    c->measured = c->engine->make_measured();
    c->command = c->engine->make_command();
    if (!c->driver || !c->driver->open(c->measured, diags)) {
      c->error = "the driver does not open: " + itasc::bench::errors_of(diags);
      return c;
    }
    if (const rt::Status s = c->engine->start(c->measured); !s.ok()) {
      c->error = std::string("start: ") + s.reason;
      return c;
    }
    c->q0.assign(c->engine->q().begin(), c->engine->q().end());
    c->restart();
    if (const rt::Status s = c->cycle(); !s.ok())
      c->error = std::string("first cycle: ") + s.reason;
    c->restart();
    return c;
  }
  rt::Status cycle() noexcept {
    rt::Status s = driver->read(measured);
    if (!s.ok()) return s;
    s = engine->update(measured, command);
    if (!s.ok()) return s;
    return driver->write(command, engine->driver_view());
  }
  void restart() {
    (void)static_cast<rt::SimulationDriver&>(*driver).set_positions(q0);
    (void)engine->set_configuration(q0);
    for (int l = 0; l < levels; ++l)
      (void)engine->start_generator(itasc::bench::synthetic_generator(l));
  }
};

// One deployment per case, kept for the program's lifetime (Google Benchmark calls a case's
// function once per repetition and per trial run).
EngineCase& engine_case(int arms, int levels, bool hqp) {
  static std::map<std::tuple<int, int, bool>, std::unique_ptr<EngineCase>> cases;
  auto& c = cases[{arms, levels, hqp}];
  if (!c) c = EngineCase::make(itasc::bench::write_synthetic_app(arms, levels, hqp), levels);
  return *c;
}

void ScalingCycle(benchmark::State& state, int arms, int levels, bool hqp) {
  EngineCase* c = &engine_case(arms, levels, hqp);
  if (c->error.empty()) c->restart();
  if (!c->error.empty()) {
    state.SkipWithError(c->error.c_str());
    return;
  }
  int k = 0;
  long not_ok = 0;
  for (auto _ : state) {
    const rt::Status s = c->cycle();
    if (!s.ok()) {
      ++not_ok;
      state.SkipWithError(s.reason);
      break;
    }
    if (++k == kRestartEvery) {
      state.PauseTiming();
      c->restart();
      k = 0;
      state.ResumeTiming();
    }
  }
  state.counters["not_ok"] = static_cast<double>(not_ok);
  state.counters["joints"] = synthetic_joints(arms);
}

const bool registered = [] {
  for (const bool hqp : {false, true})
    for (const int levels : kLevels)
      for (const int arms : kArms) {
        const std::string base = std::string("Scaling/") + (hqp ? "HQP" : "WDLS") + "/L" +
                                 std::to_string(levels) + "/n" +
                                 std::to_string(synthetic_joints(arms));
        benchmark::RegisterBenchmark((base + "/solve").c_str(), ScalingSolve, arms, levels, hqp)
            ->MinTime(0.1)
            ->Unit(benchmark::kMicrosecond);
        benchmark::RegisterBenchmark((base + "/cycle").c_str(), ScalingCycle, arms, levels, hqp)
            ->MinTime(0.1)
            ->Unit(benchmark::kMicrosecond);
      }
  return true;
}();

}  // namespace
