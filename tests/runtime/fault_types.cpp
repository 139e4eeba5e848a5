// Component types that go wrong on purpose, for the fault tests (issue 21): a driver whose
// measurement turns NaN or inf, a setpoint generator and a constraint controller whose outputs
// do, and a solver that fails at a level. Each behaves like a plain component until its fault
// is due. Registered in a test registry (fault_types.hpp) and, for `itasc_faulty run`, as
// built-in types of that test build of the command line (fault_cli_types.cpp).
#include "fault_types.hpp"

#include <cmath>
#include <fstream>
#include <limits>

#include "itasc/runtime/driver.hpp"
#include "itasc/solver/solver.hpp"

namespace itasc::testing {

using runtime::ArraySize;
using runtime::PropertySpec;
using V = runtime::ValueType;
using K = model::ComponentKind;

namespace {

double bad_value(const std::string& name) {
  if (name == "inf") return std::numeric_limits<double>::infinity();
  if (name == "-inf") return -std::numeric_limits<double>::infinity();
  return std::numeric_limits<double>::quiet_NaN();
}

PropertySpec value_spec() {
  return PropertySpec("fault_value", V::Text)
      .default_to(std::string("nan"))
      .one_of({"nan", "inf", "-inf"})
      .described("what the faulty output becomes");
}

// The kinematic simulation, whose measurement of one joint turns bad from read `fault_cycle`
// on; every command written is recorded and saved to `record` (one line per write: the engine
// time, then each joint's qdot) when the driver closes.
class FaultyDriver final : public runtime::Driver {
 public:
  FaultyDriver(const runtime::DriverContext& ctx, const runtime::Config& c)
      : sim_(ctx, options(c)),
        fault_cycle_(c.integer("fault_cycle")),
        value_(bad_value(c.text("fault_value"))),
        in_q_(c.text("fault_in") == "q"),
        fail_read_(c.boolean("fail_read")),
        record_(c.text("record")) {
    for (std::size_t i = 0; i < ctx.joint_names.size(); ++i) {
      const std::string& n = ctx.joint_names[i];
      const std::string& want = c.text("fault_joint");
      if (n == want || (n.size() > want.size() && n.ends_with("." + want)))
        joint_ = static_cast<int>(i);
    }
    rows_.reserve(1 << 16);
  }
  static runtime::SimulationDriver::Options options(const runtime::Config& c) {
    runtime::SimulationDriver::Options o;
    o.period = c.given("period") ? c.real("period") : 0.0;
    return o;
  }
  bool open(runtime::Measured& first, Diagnostics& diags) override {
    return sim_.open(first, diags);
  }
  runtime::Status read(runtime::Measured& m) noexcept override {
    const runtime::Status s = sim_.read(m);
    ++reads_;
    if (fault_cycle_ > 0 && reads_ >= fault_cycle_) {
      if (fail_read_) {
        return runtime::fail(runtime::StatusCode::DriverFailed, "the robot stopped answering");
      }
      if (joint_ >= 0) (in_q_ ? m.q : m.qdot)[static_cast<std::size_t>(joint_)] = value_;
    }
    return s;
  }
  runtime::Status write(const runtime::Command& c, const runtime::DriverView& v) noexcept override {
    if (rows_.size() < rows_.capacity()) {
      rows_.push_back(v.time);
      for (double x : c.qdot) rows_.push_back(x);
    }
    return sim_.write(c, v);
  }
  void close() noexcept override {
    sim_.close();
    if (record_.empty()) return;
    std::ofstream out(record_);
    const std::size_t n = sim_.positions().size() + 1;
    for (std::size_t k = 0; k + n <= rows_.size(); k += n) {
      for (std::size_t i = 0; i < n; ++i) out << (i ? "," : "") << rows_[k + i];
      out << '\n';
    }
  }
  double period() const noexcept override { return sim_.period(); }
  std::size_t limit_clamps() const noexcept override { return sim_.limit_clamps(); }

 private:
  runtime::SimulationDriver sim_;
  long long fault_cycle_ = 0, reads_ = 0;
  double value_;
  bool in_q_;
  bool fail_read_;
  int joint_ = -1;
  std::string record_;
  std::vector<double> rows_;
};

// A constant setpoint (as SimpleGenerator6D) whose output `fault_index` turns bad `fault_after`
// seconds after it started.
class FaultyGenerator final : public runtime::SetpointGenerator {
 public:
  FaultyGenerator(std::vector<double> setpoint, double fault_after, int index, double value,
                  bool in_position)
      : pos_(std::move(setpoint)),
        vel_(pos_.size(), 0.0),
        fault_after_(fault_after),
        index_(index),
        value_(value),
        in_position_(in_position) {}
  std::size_t size() const noexcept override { return pos_.size(); }
  runtime::Status start(std::span<const double>) noexcept override {
    running_ = true;
    t_ = 0.0;
    return {};
  }
  void stop() noexcept override { running_ = false; }
  runtime::Status set_goal(std::span<const double>) noexcept override { return {}; }
  runtime::Status step(double dt) noexcept override {
    t_ += dt;
    if (t_ >= fault_after_ - 1e-9 && index_ >= 0 &&
        static_cast<std::size_t>(index_) < pos_.size()) {
      (in_position_ ? pos_ : vel_)[static_cast<std::size_t>(index_)] = value_;
    }
    return {};
  }
  std::span<const double> position() const noexcept override { return pos_; }
  std::span<const double> velocity() const noexcept override { return vel_; }
  bool running() const noexcept override { return running_; }
  bool finished() const noexcept override { return true; }

 private:
  std::vector<double> pos_, vel_;
  double fault_after_;
  int index_;
  double value_;
  bool in_position_;
  bool running_ = false;
  double t_ = 0.0;
};

// A joint-space proportional controller whose ydot_d[`fault_index`] turns bad from its
// `fault_after`-th compute on.
class FaultyController final : public runtime::ConstraintController {
 public:
  FaultyController(std::size_t m, double kp, long long after, int index, double value)
      : m_(m), kp_(kp), after_(after), index_(index), value_(value) {}
  std::size_t outputs() const noexcept override { return m_; }
  runtime::Status compute(const runtime::CcInput& in,
                          const runtime::CcOutput& out) noexcept override {
    ++calls_;
    for (std::size_t i = 0; i < m_; ++i) {
      out.error[i] = in.y_d[i] - in.y[i];
      out.ydot_d[i] = in.ydot_ff[i] + kp_ * out.error[i];
      out.weights[i] = 1.0;
    }
    if (after_ > 0 && calls_ >= after_ && index_ >= 0 && static_cast<std::size_t>(index_) < m_) {
      out.ydot_d[static_cast<std::size_t>(index_)] = value_;
    }
    return {};
  }

 private:
  std::size_t m_;
  double kp_;
  long long after_, calls_ = 0;
  int index_;
  double value_;
};

// The WDLS solver, which from its `fail_after`-th cycle on reports a failure at level
// `fail_level` (1-based) with zero q̇, as a solver given a broken problem does. Cycles are
// counted as solves of the problem it was first given: the engine solves a second one, with
// saturated joints fixed, in cycles where joints reach their limits.
class FailingSolver final : public solver::Solver {
 public:
  FailingSolver(const solver::ProblemLayout& layout, long long after, int level)
      : inner_(layout), after_(after), level_(level) {}
  solver::Status solve(const solver::Problem& p,
                       Eigen::Ref<Eigen::VectorXd> qdot) noexcept override {
    if (first_ == nullptr) first_ = &p;
    if (&p == first_) ++solves_;
    const solver::Status s = inner_.solve(p, qdot);
    if (after_ > 0 && solves_ >= after_) {
      qdot.setZero();
      return {solver::StatusCode::InvalidInput, level_ - 1,
              "a level's rows could not be factorised"};
    }
    return s;
  }
  const solver::Report& report() const noexcept override { return inner_.report(); }
  std::string_view type() const noexcept override { return "test::FailingSolver"; }

 private:
  solver::WdlsSolver inner_;
  long long after_, solves_ = 0;
  int level_;
  const solver::Problem* first_ = nullptr;
};

}  // namespace

runtime::ComponentType faulty_driver_type() {
  runtime::ComponentType t{
      "test::FaultyDriver", K::Driver,
      "the kinematic simulation, whose measurement of a joint turns NaN or inf",
      runtime::driver_properties(
          {PropertySpec("fault_cycle", V::Count)
               .default_to(0.0)
               .described("first bad read (0: none)"),
           PropertySpec("fault_joint", V::Text).default_to(std::string("")).described("joint name"),
           value_spec(),
           PropertySpec("fault_in", V::Text).default_to(std::string("q")).one_of({"q", "qdot"}),
           PropertySpec("fail_read", V::Boolean).default_to(0.0).described("read fails instead"),
           PropertySpec("record", V::Text).default_to(std::string("")).described("command file")})};
  t.make_driver = [](const runtime::Config& c, const runtime::DriverContext& ctx) {
    return std::unique_ptr<runtime::Driver>(std::make_unique<FaultyDriver>(ctx, c));
  };
  return t;
}

runtime::ComponentType faulty_generator_type() {
  runtime::ComponentType t{
      "test::FaultyGenerator",
      K::SetpointGenerator,
      "a constant setpoint whose output turns NaN or inf after a while",
      {PropertySpec("setpoint", V::RealArray).needed().sized(ArraySize::by("n_outputs")),
       PropertySpec("fault_after", V::Real).default_to(0.1).at_least(0.0).described("s"),
       PropertySpec("fault_index", V::Count).default_to(1.0).described("1-based output"),
       value_spec(),
       PropertySpec("fault_in", V::Text)
           .default_to(std::string("position"))
           .one_of({"position", "velocity"})}};
  t.make_generator = [](const runtime::Config& c, const runtime::DeployContext&) {
    const std::span<const double> s = c.reals("setpoint");
    return std::unique_ptr<runtime::SetpointGenerator>(std::make_unique<FaultyGenerator>(
        std::vector<double>(s.begin(), s.end()), c.real("fault_after"),
        static_cast<int>(c.integer("fault_index")) - 1, bad_value(c.text("fault_value")),
        c.text("fault_in") == "position"));
  };
  return t;
}

runtime::ComponentType faulty_controller_type() {
  runtime::ComponentType t{
      "test::FaultyController",
      K::ConstraintController,
      "a joint-space P controller whose desired velocity turns NaN or inf",
      {PropertySpec("Kp", V::Real).default_to(2.0).at_least(0.0),
       PropertySpec("fault_after", V::Count).default_to(0.0).described("computes (0: never)"),
       PropertySpec("fault_index", V::Count).default_to(1.0).described("1-based output"),
       value_spec()}};
  t.space = runtime::OutputSpace::Joint;
  t.make_controller = [](const runtime::Config& c, const runtime::DeployContext& ctx) {
    return std::unique_ptr<runtime::ConstraintController>(std::make_unique<FaultyController>(
        static_cast<std::size_t>(ctx.outputs), c.real("Kp"), c.integer("fault_after"),
        static_cast<int>(c.integer("fault_index")) - 1, bad_value(c.text("fault_value"))));
  };
  return t;
}

runtime::ComponentType failing_solver_type() {
  runtime::ComponentType t{
      "test::FailingSolver",
      K::Solver,
      "WDLS that fails at a level after a number of solves",
      {PropertySpec("fail_after", V::Count).default_to(0.0).described("solves (0: never)"),
       PropertySpec("fail_level", V::Count).default_to(1.0).at_least(1.0).described("1-based")}};
  t.make_solver = [](const runtime::Config& c, const solver::ProblemLayout& layout) {
    return std::unique_ptr<solver::Solver>(std::make_unique<FailingSolver>(
        layout, c.integer("fail_after"), static_cast<int>(c.integer("fail_level"))));
  };
  return t;
}

runtime::Registry fault_registry() {
  runtime::Registry r = runtime::builtin_registry();
  r.add(faulty_driver_type());
  r.add(faulty_generator_type());
  r.add(faulty_controller_type());
  r.add(failing_solver_type());
  return r;
}

}  // namespace itasc::testing
