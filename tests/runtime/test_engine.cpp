// The engine on the shipped drawer example: deployment, the rows it builds, run-time changes,
// allocation-free cycles, and deployment diagnostics for properties written wrong.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "alloc_counter.hpp"
#include "itasc/core/source.hpp"
#include "itasc/model/catalog.hpp"
#include "itasc/model/model.hpp"
#include "itasc/runtime/driver.hpp"
#include "itasc/runtime/engine.hpp"
#include "itasc/runtime/registry.hpp"
#include "itasc/solver/solver.hpp"
#include "support.hpp"

namespace itasc::runtime {
namespace {

namespace fs = std::filesystem;
const std::string kExample = "examples/02_open_drawer/app.lua";

std::optional<model::Model> load(const std::string& file, Diagnostics& d) {
  model::LoadAndCheckOptions lo;
  static const model::Catalog catalog = runtime_catalog();
  lo.catalog = &catalog;
  return model::load_and_check(file, lo, d);
}

// The engine driven by the model's driver, as `itasc run` drives it: read -> update -> write.
struct Loop {
  explicit Loop(Engine& engine) : e(engine), m(engine.make_measured()), c(engine.make_command()) {
    Diagnostics d;
    driver = make_driver(e, d);
    EXPECT_TRUE(driver && driver->open(m, d)) << d.size();
    e.connect(driver.get());
  }
  ~Loop() { e.connect(nullptr); }
  Status start() { return e.start(m); }
  Status cycle() noexcept {
    Status s = driver->read(m);
    if (!s.ok()) return s;
    s = e.update(m, c);
    if (s.failed()) return s;
    const Status w = driver->write(c, e.driver_view());
    return w.ok() ? s : w;
  }
  SimulationDriver& sim() { return dynamic_cast<SimulationDriver&>(*driver); }
  Engine& e;
  std::unique_ptr<Driver> driver;
  Measured m;
  Command c;
};

int task_index(const Engine& e, std::string_view name) {
  for (std::size_t i = 0; i < e.task_count(); ++i) {
    if (e.task(i).name == name) return static_cast<int>(i);
  }
  return -1;
}

TEST(Registry, AgreesWithTheVerifiersCatalog) {
  // Every type `itasc check` accepts can be deployed, with the same kind, and the other way
  // (the catalog is made from the registry; this holds the factories to it).
  const model::Catalog check = builtin_registry().catalog();
  const Registry& reg = builtin_registry();
  for (const model::ComponentType& t : check.types) {
    const ComponentType* r = reg.find(t.name);
    ASSERT_NE(r, nullptr) << t.name << " is in the catalog but not in the runtime registry";
    EXPECT_EQ(r->kind, t.kind) << t.name;
  }
  for (const ComponentType& r : reg.types()) {
    const model::ComponentType* t = check.find(r.name);
    ASSERT_NE(t, nullptr) << r.name << " is in the runtime registry but not in the catalog";
    EXPECT_EQ(t->kind, r.kind) << r.name;
    // Each kind that the registry builds itself has its factory.
    if (r.kind == model::ComponentKind::ConstraintController) {
      EXPECT_TRUE(r.make_controller) << r.name;
    }
    if (r.kind == model::ComponentKind::SetpointGenerator) {
      EXPECT_TRUE(r.make_generator) << r.name;
    }
    if (r.kind == model::ComponentKind::Solver) {
      EXPECT_TRUE(r.make_solver) << r.name;
    }
  }
}

class Drawer : public ::testing::Test {
 protected:
  void SetUp() override {
    m = load(kExample, diags);
    ASSERT_TRUE(m) << itasc::testing::rendered(diags);
    ASSERT_FALSE(diags.has_errors());
  }
  std::unique_ptr<Engine> deploy(bool charts) {
    DeployOptions o;
    o.load_statecharts = charts;
    auto e = Engine::deploy(*m, o, diags);
    std::ostringstream out;
    render_text(out, diags);
    EXPECT_TRUE(e) << out.str();
    return e;
  }
  Diagnostics diags;
  std::optional<model::Model> m;
};

TEST_F(Drawer, DeploysEveryEntity) {
  auto e = deploy(true);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->joint_names().size(), 17u);  // torso, two 7-DOF arms, head
  EXPECT_EQ(e->joint_names()[0], "pr2.torso_lift_joint");
  ASSERT_EQ(e->object_joint_names().size(), 2u);  // the drawer and the door
  EXPECT_EQ(e->object_joint_names()[0], "upper_drawer.upper_drawer_joint");
  ASSERT_EQ(e->task_count(), 4u);
  EXPECT_TRUE(e->task(0).feature_space);
  EXPECT_EQ(e->task(0).y.size(), 6u);
  EXPECT_FALSE(e->task(3).feature_space);
  EXPECT_EQ(e->task(3).y.size(), 17u);
  EXPECT_EQ(e->period(), 0.001);
  // The driver file's initial positions, from the driver's first measurement.
  Loop loop(*e);
  EXPECT_DOUBLE_EQ(loop.m.q[0], 0.25);
  ASSERT_EQ(loop.start().code, StatusCode::Working);
  EXPECT_DOUBLE_EQ(e->q()[0], 0.25);
  // What the driver is given: the scene, the frames of the tasks, one graspable pair.
  const DriverContext& c = e->driver_context();
  EXPECT_EQ(c.path, "app.drivers[1]");
  ASSERT_EQ(c.entities.size(), 2u);
  EXPECT_EQ(c.entities[0].name, "pr2");
  EXPECT_EQ(c.entities[0].joints.size(), 17u);
  EXPECT_TRUE(c.entities[0].urdf.ends_with("robots/pr2.urdf")) << c.entities[0].urdf;
  EXPECT_FALSE(c.entities[1].robot);
  ASSERT_EQ(c.grasp_pairs.size(), 1u);
  EXPECT_EQ(c.frames[c.grasp_pairs[0].tool_frame], "pr2.r_gripper_tool_frame");
  EXPECT_EQ(c.frames[c.grasp_pairs[0].object_frame], "upper_drawer.handle");
  EXPECT_EQ(c.grasp_pairs[0].object_joint, 0);
  EXPECT_EQ(e->chart_names(),
            (std::vector<std::string>{"application", "itasc", "pull_drawer_handle",
                                      "keep_joint_config"}));
}

// A = C_q - C_f H J_q: the feature coordinates move as A predicts. Checked by finite
// differences of the inverse position kinematics, which do not use any Jacobian: this catches
// wrong twist reference points and frames.
TEST_F(Drawer, TaskRowsPredictTheMotionOfTheFeatureCoordinates) {
  auto e = deploy(false);
  ASSERT_TRUE(e);
  std::mt19937 rng(42);
  std::normal_distribution<double> n01(0.0, 1.0);
  const std::vector<double> q0(e->q().begin(), e->q().end());
  for (const char* name : {"pull_drawer_handle", "open_drawer"}) {
    const int ti = task_index(*e, name);
    ASSERT_GE(ti, 0);
    for (int trial = 0; trial < 20; ++trial) {
      std::vector<double> q = q0, v(q0.size());
      for (std::size_t i = 0; i < q.size(); ++i) {
        q[i] += 0.05 * n01(rng);
        v[i] = n01(rng);
      }
      q[0] = 0.25;  // the torso: keep it inside its short range
      ASSERT_TRUE(e->set_configuration(q).ok());
      const std::vector<double> y0(e->task(ti).y.begin(), e->task(ti).y.end());
      const Eigen::MatrixXd A = e->task_rows(ti);
      const double eps = 1e-6;
      std::vector<double> q1 = q;
      for (std::size_t i = 0; i < q.size(); ++i) q1[i] += eps * v[i];
      ASSERT_TRUE(e->set_configuration(q1).ok());
      const Eigen::VectorXd pred = A * Eigen::Map<const Eigen::VectorXd>(v.data(), v.size());
      for (int k = 0; k < 6; ++k) {
        const double fd = (e->task(ti).y[k] - y0[k]) / eps;
        EXPECT_NEAR(fd, pred[k], 1e-4 * (1.0 + std::abs(pred[k])))
            << name << " output " << k + 1 << " trial " << trial;
      }
    }
  }
}

TEST_F(Drawer, CyclesAllocateNothing) {
  auto e = deploy(false);
  ASSERT_TRUE(e);
  Loop loop(*e);
  ASSERT_TRUE(loop.start().ok());
  ASSERT_TRUE(e->start_generator("approach_trajectory_generator").ok());
  ASSERT_TRUE(e->start_generator("desired_joint_config_generator").ok());
  for (int i = 0; i < 50; ++i) ASSERT_TRUE(loop.cycle().ok());
  const std::size_t events_before = e->events().size();
  {
    itasc::testing::AllocationCounter counter;
    for (int i = 0; i < 2000; ++i) {
      const Status r = loop.cycle();
      if (!r.ok()) {
        ADD_FAILURE() << r.reason;
        break;
      }
    }
    EXPECT_EQ(counter.count(), 0u);
  }
  EXPECT_EQ(e->events().size(), events_before);  // steady motion: nothing raised meanwhile
  double fastest = 0.0;
  for (double v : e->qdot()) fastest = std::max(fastest, std::abs(v));
  EXPECT_GT(fastest, 1e-3);  // the arm is moving
}

TEST_F(Drawer, RunTimeChangesAreCheckedAndNamed) {
  auto e = deploy(false);
  ASSERT_TRUE(e);
  const Outcome p = e->set_task_priority("keep_joint_config", 7);
  EXPECT_EQ(p.code, StatusCode::InvalidArgument);
  EXPECT_EQ(p.message, "priority 7 is not a level of this model (levels: 1, 2, 3)");
  EXPECT_EQ(e->set_task_enabled("pull_drawer_handel", false).message,
            "unknown task 'pull_drawer_handel'; did you mean 'pull_drawer_handle'?");
  EXPECT_EQ(e->set_task_weight("open_drawer", -1.0).message,
            "weight of task 'open_drawer' must be a finite number >= 0");
  EXPECT_EQ(e->start_generator("approach").message, "unknown setpoint generator 'approach'");
  const Outcome ok = e->set_task_priority("keep_joint_config", 2);
  EXPECT_TRUE(ok.ok());
  EXPECT_EQ(ok.message, "");
  EXPECT_EQ(e->task(3).priority, 2);
  EXPECT_TRUE(e->set_task_enabled("open_drawer", false).ok());
  EXPECT_FALSE(e->task(1).enabled);
}

TEST_F(Drawer, StatechartsCommandTheTasks) {
  auto e = deploy(true);
  ASSERT_TRUE(e);
  Loop loop(*e);
  ASSERT_TRUE(loop.start().ok());
  // Entering the lifecycle: the iTaSC level switched the pull off and started reaching.
  EXPECT_FALSE(e->task(1).enabled);
  EXPECT_TRUE(e->task(0).enabled);
  const auto states = e->active_states();
  EXPECT_EQ(states[1], "itasc: root.running.reaching");
  EXPECT_EQ(states[0], "application: root.running");
}

// A copy of the example, with one file changed, in a fresh folder.
std::string copy_example(const std::string& name, const std::string& file,
                         const std::string& from, const std::string& to) {
  const fs::path dir = fs::temp_directory_path() / ("itasc_" + std::to_string(getpid()) + "_" + name);
  fs::remove_all(dir);
  fs::copy("examples/02_open_drawer", dir, fs::copy_options::recursive);
  const fs::path p = dir / file;
  std::string text = read_file(p.string()).value();
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  std::ofstream(p) << text;
  return (dir / "app.lua").string();
}

TEST(DeployDiagnostics, MisspelledPropertyInACpfFile) {
  const std::string app = copy_example("misspelled", "approach_traj_gen.cpf",
                                       "name=\"max_acc\"", "name=\"max_accel\"");
  Diagnostics d;
  auto m = load(app, d);
  ASSERT_TRUE(m) << itasc::testing::rendered(d);
  auto e = Engine::deploy(*m, {}, d);
  EXPECT_FALSE(e);
  std::vector<std::string> lines;
  for (const Diagnostic& x : d.items()) lines.push_back(format_line(x) + " | " + x.help);
  const std::string cpf = fs::path(app).parent_path().string() + "/approach_traj_gen.cpf";
  const int line = [&] {
    std::istringstream in(read_file(cpf).value());
    std::string l;
    for (int n = 1; std::getline(in, l); ++n) {
      if (l.find("max_accel") != std::string::npos) return n;
    }
    return 0;
  }();
  ASSERT_EQ(lines.size(), 2u) << lines[0];
  EXPECT_EQ(lines[0], cpf + ":" + std::to_string(line) +
                          ": err@ app.setpoint_generators[1].config[1].max_accel: unknown property "
                          "'max_accel' for trajectory_generators::nAxesGeneratorPos | did you "
                          "mean 'max_acc'?");
  // Written wrong, so also missing: never a silent default.
  EXPECT_NE(lines[1].find("err@ app.setpoint_generators[1]: missing required property 'max_acc'"),
            std::string::npos)
      << lines[1];
}

TEST(DeployDiagnostics, IllTypedInlinePropertyAndUnknownJoint) {
  std::string app = copy_example("inline", "tasks.lua", "{margin = 0.15, Kp = 2.0}",
                                 "{margin = \"wide\", Kp = 2.0}");
  {
    std::string drv = read_file(fs::path(app).parent_path() / "pr2driver.lua").value();
    drv.replace(drv.find("r_elbow_flex_joint ="), 20, "r_elbow_flx_joint =");
    std::ofstream(fs::path(app).parent_path() / "pr2driver.lua") << drv;
  }
  Diagnostics d;
  auto m = load(app, d);
  ASSERT_TRUE(m) << itasc::testing::rendered(d);
  EXPECT_FALSE(Engine::deploy(*m, {}, d));
  std::string all;
  for (const Diagnostic& x : d.items()) all += format_line(x) + " | " + x.help + "\n";
  EXPECT_NE(all.find("err@ app.itasc.tasks[3].cc.config[1].margin: property 'margin': expected a "
                     "double but got a string"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("no moving joint 'r_elbow_flx_joint' in pr2 | did you mean "
                     "'r_elbow_flex_joint'?"),
            std::string::npos)
      << all;
}

}  // namespace
}  // namespace itasc::runtime

namespace itasc::runtime {
namespace {

const char* const kSolverLine = "type=\"iTaSC::WDLSPriorVelSolver\"}";

// The example with its Solver entity given `config` (and optionally another type).
std::unique_ptr<Engine> deploy_with_solver(const std::string& tag, const std::string& solver,
                                           Diagnostics& d) {
  const std::string app = copy_example(tag, "itasc.lua", kSolverLine, solver);
  auto m = load(app, d);
  if (!m) return nullptr;
  DeployOptions o;
  o.load_statecharts = false;
  return Engine::deploy(*m, o, d);
}

// Runs the reaching motion a few cycles so every level has rows.
void reach(Engine& e) {
  Loop loop(e);
  ASSERT_TRUE(loop.start().ok());
  ASSERT_TRUE(e.start_generator("approach_trajectory_generator").ok());
  ASSERT_TRUE(e.start_generator("desired_joint_config_generator").ok());
  for (int i = 0; i < 20; ++i) ASSERT_TRUE(loop.cycle().ok());
}

// docs/design.md (Solvers, WDLS): lambda from sigma_min and d = 1 / bound_max.
double wdls_lambda(double sigma_min, double bound_max) {
  const double d = 1.0 / bound_max;
  if (sigma_min <= d / 2) return d / 2;
  if (sigma_min >= d) return 0.0;
  return std::sqrt(sigma_min * (d - sigma_min));
}

TEST(SolverConfig, BoundMaxFromTheModelReachesTheSolver) {
  // Default 5.75: d = 0.17; bound_max = 0.8 from the model: d = 1.25, every level with a
  // smallest singular value below 1.25 is damped by the rule.
  for (const double bound_max : {5.75, 0.8}) {
    Diagnostics d;
    const std::string solver =
        bound_max == 5.75 ? std::string(kSolverLine)
                          : "type=\"iTaSC::WDLSPriorVelSolver\", config = {{bound_max = 0.8}}}";
    auto e = deploy_with_solver(bound_max == 5.75 ? "solver_default" : "solver_bound", solver, d);
    ASSERT_TRUE(e) << itasc::testing::rendered(d);
    EXPECT_EQ(e->solver().type(), "iTaSC::WDLSPriorVelSolver");
    reach(*e);
    const solver::Report& rep = e->solver().report();
    ASSERT_EQ(rep.levels.size(), 3u);
    int at_floor = 0;
    for (std::size_t l = 0; l < rep.levels.size(); ++l) {
      const solver::LevelReport& lv = rep.levels[l];
      EXPECT_NEAR(lv.damping, wdls_lambda(lv.sigma_min, bound_max), 1e-12)
          << "level " << l + 1 << " sigma_min " << lv.sigma_min << " bound_max " << bound_max;
      if (lv.damping == 0.5 / bound_max) ++at_floor;
    }
    // Levels with a (near) rank-deficient projection are damped with d / 2 = 1 / (2 bound_max):
    // 0.087 by default, 0.625 with the model's value.
    EXPECT_GT(at_floor, 0) << bound_max;
  }
}

TEST(SolverConfig, HqpOptionsFromAPropertyFile) {
  const std::string dir =
      fs::path(copy_example("solver_cpf", "itasc.lua", kSolverLine,
                            "type=\"itasc::HQPVelSolver\", config = {\"file://solver.cpf\"}}"))
          .parent_path()
          .string();
  std::ofstream(dir + "/solver.cpf")
      << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<properties>\n"
         "  <simple name=\"damping\" type=\"double\"><value>0.05</value></simple>\n"
         "  <simple name=\"max_iterations\" type=\"uint\"><value>200</value></simple>\n"
         "</properties>\n";
  Diagnostics d;
  auto m = load(dir + "/app.lua", d);
  ASSERT_TRUE(m) << itasc::testing::rendered(d);
  DeployOptions o;
  o.load_statecharts = false;
  auto e = Engine::deploy(*m, o, d);
  ASSERT_TRUE(e) << itasc::testing::rendered(d);
  EXPECT_EQ(e->solver().type(), "itasc::HQPVelSolver");
  reach(*e);
  for (const solver::LevelReport& lv : e->solver().report().levels) {
    EXPECT_DOUBLE_EQ(lv.damping, 0.05);
  }
}

TEST(SolverConfig, UnknownAndIllTypedParametersAreLocatedDiagnostics) {
  Diagnostics d;
  auto e = deploy_with_solver(
      "solver_bad", "type=\"iTaSC::WDLSPriorVelSolver\",\n    config = {{bound_mx = 10, "
                    "pinv_threshold = \"small\"}, {bound_max = -1}}}",
      d);
  EXPECT_FALSE(e);
  std::vector<std::string> lines;
  for (const Diagnostic& x : d.items()) lines.push_back(format_line(x) + " | " + x.help);
  const std::string file =
      (fs::temp_directory_path() / ("itasc_" + std::to_string(getpid()) + "_solver_bad") /
       "itasc.lua")
          .string();
  const int line = [&] {
    std::istringstream in(read_file(file).value());
    std::string l;
    for (int n = 1; std::getline(in, l); ++n) {
      if (l.find("bound_mx") != std::string::npos) return n;
    }
    return 0;
  }();
  const std::string at = file + ":" + std::to_string(line) + ": err@ app.itasc.solver.config[";
  ASSERT_EQ(lines.size(), 3u) << lines[0];
  EXPECT_EQ(lines[0], at + "1].bound_mx: unknown property 'bound_mx' for "
                           "iTaSC::WDLSPriorVelSolver | did you mean 'bound_max'?");
  EXPECT_EQ(lines[1], at + "2].bound_max: property 'bound_max': number value=-1 beneath "
                           "min=1e-09 | ");
  EXPECT_EQ(lines[2], at + "1].pinv_threshold: property 'pinv_threshold': expected a double but "
                           "got a string | ");
}

}  // namespace
}  // namespace itasc::runtime

namespace itasc::runtime {
namespace {

// The drawer application with the hierarchical QP solver: a copy of the example with the
// Solver's type changed, nothing else.
class HqpDrawer : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(hqp.replace("itasc.lua", "type=\"iTaSC::WDLSPriorVelSolver\"",
                          "type=\"itasc::HQPVelSolver\""),
              1);
  }
  itasc::testing::ModelCopy hqp{"examples/02_open_drawer",
                                ::testing::UnitTest::GetInstance()->current_test_info()->name()};
  const std::string kHqpExample = hqp.path("app.lua");
};

TEST_F(HqpDrawer, CyclesAllocateNothingAndEveryLevelIsSolved) {
  Diagnostics d;
  auto m = load(kHqpExample, d);
  ASSERT_TRUE(m) << itasc::testing::rendered(d);
  DeployOptions o;
  o.load_statecharts = false;
  auto e = Engine::deploy(*m, o, d);
  ASSERT_TRUE(e) << itasc::testing::rendered(d);
  ASSERT_EQ(e->solver().type(), "itasc::HQPVelSolver");
  Loop loop(*e);
  ASSERT_TRUE(loop.start().ok());
  ASSERT_TRUE(e->start_generator("approach_trajectory_generator").ok());
  ASSERT_TRUE(e->start_generator("desired_joint_config_generator").ok());
  for (int i = 0; i < 50; ++i) ASSERT_TRUE(loop.cycle().ok());
  const int cycles = 2000;
  std::vector<std::uint8_t> level_ok(cycles, 1);
  {
    itasc::testing::AllocationCounter counter;
    for (int i = 0; i < cycles; ++i) {
      const Status r = loop.cycle();
      if (!r.ok()) {
        ADD_FAILURE() << r.reason;
        break;
      }
      for (const solver::LevelReport& lv : e->solver().report().levels) {
        if (lv.code != solver::StatusCode::Ok) level_ok[i] = 0;
      }
    }
    EXPECT_EQ(counter.count(), 0u);
  }
  EXPECT_EQ(std::count(level_ok.begin(), level_ok.end(), 0), 0)
      << "cycles with a level the HQP solver did not solve";
  double fastest = 0.0;
  for (double v : e->qdot()) fastest = std::max(fastest, std::abs(v));
  EXPECT_GT(fastest, 1e-3);  // the arm is moving
}

TEST_F(HqpDrawer, TheWholeApplicationSolvesEveryLevelOfEveryCycle) {
  Diagnostics d;
  auto m = load(kHqpExample, d);
  ASSERT_TRUE(m) << itasc::testing::rendered(d);
  auto e = Engine::deploy(*m, {}, d);
  ASSERT_TRUE(e) << itasc::testing::rendered(d);
  Loop loop(*e);
  Status r = loop.start();
  long long cycles = 0, unsolved = 0;
  std::string first;
  while (r.code == StatusCode::Working && cycles < 30000) {
    r = loop.cycle();
    ASSERT_FALSE(r.failed()) << r.reason;
    ++cycles;
    const auto& levels = e->solver().report().levels;
    for (std::size_t l = 0; l < levels.size(); ++l) {
      if (levels[l].code == solver::StatusCode::Ok) continue;
      if (unsolved++ == 0) {
        first = "t=" + std::to_string(e->time()) + " level " + std::to_string(l + 1) + " code " +
                std::to_string(static_cast<int>(levels[l].code));
      }
    }
  }
  EXPECT_EQ(r.code, StatusCode::Finished) << e->final_state();
  EXPECT_TRUE(e->completed()) << e->final_state();
  EXPECT_EQ(unsolved, 0) << "first: " << first << " of " << cycles << " cycles";
}

}  // namespace
}  // namespace itasc::runtime

namespace itasc::runtime {
namespace {

// joint_limit_margin from the HQP solver's config reaches the q̇ bounds: a joint 0.05 rad above
// its lower limit is inside a 0.1 margin and is driven out at its velocity limit; with the
// default 0.01 margin the tasks move it as they need. The acceleration limits (which would
// spread that over many cycles) are lifted: this is about the position bounds.
TEST(SolverConfig, JointLimitMarginReachesTheBounds) {
  std::vector<double> qdot_of_joint;
  for (const char* config : {"", ", config = {{joint_limit_margin = 0.1}}"}) {
    Diagnostics d;
    const std::string app =
        copy_example(std::string("margin") + (config[0] ? "_wide" : "_default"), "itasc.lua",
                     kSolverLine, std::string("type=\"itasc::HQPVelSolver\"") + config + "}");
    const fs::path cpf = fs::path(app).parent_path() / "pr2robot.cpf";
    std::string text = read_file(cpf.string()).value();
    text.replace(text.find("</properties>"), 13,
                 "<simple name=\"acceleration_limit\" type=\"double\"><value>1e6</value>"
                 "</simple></properties>");
    std::ofstream(cpf) << text;
    auto m = load(app, d);
    ASSERT_TRUE(m) << itasc::testing::rendered(d);
    DeployOptions o;
    o.load_statecharts = false;
    auto e = Engine::deploy(*m, o, d);
    ASSERT_TRUE(e) << itasc::testing::rendered(d);
    const auto names = e->joint_names();
    const auto j = static_cast<std::size_t>(
        std::find(names.begin(), names.end(), "pr2.r_elbow_flex_joint") - names.begin());
    ASSERT_LT(j, names.size());
    Loop loop(*e);
    ASSERT_TRUE(loop.start().ok());
    std::vector<double> q(e->q().begin(), e->q().end());
    q[j] = e->lower_limits()[j] + 0.05;
    ASSERT_TRUE(loop.sim().set_positions(q).ok());
    ASSERT_TRUE(loop.cycle().ok());
    qdot_of_joint.push_back(e->qdot()[j]);
  }
  const double vmax = 3.3;  // r_elbow_flex_joint velocity limit in robots/pr2.urdf
  EXPECT_LT(qdot_of_joint[0], 0.5 * vmax) << "default margin";
  EXPECT_GT(qdot_of_joint[1], 0.5 * vmax) << "margin 0.1";
}

}  // namespace
}  // namespace itasc::runtime

namespace itasc::runtime {
namespace {

// The whole drawer application, statecharts running and events flowing (reaching, the grasp,
// pulling, the release, the lifecycle to its end): after start() no cycle allocates, neither
// the cycles without events nor those in which events reach the statecharts, their actions run
// and call itasc.* functions (every event name is known to every chart from deploy on; a host
// call copies no argument).
TEST(DrawerWithStatecharts, NoCycleAllocatesFromStartToTheFinalState) {
  Diagnostics d;
  auto m = load(kExample, d);
  ASSERT_TRUE(m) << itasc::testing::rendered(d);
  auto e = Engine::deploy(*m, {}, d);
  ASSERT_TRUE(e) << itasc::testing::rendered(d);
  Loop loop(*e);
  ASSERT_EQ(loop.start().code, StatusCode::Working);
  Status r;
  long long cycles = 0, quiet_cycles = 0, event_cycles = 0;
  std::size_t quiet_allocations = 0, event_allocations = 0;
  do {
    const std::size_t events_before = e->events().total();
    std::size_t n = 0;
    {
      itasc::testing::AllocationCounter counter;
      r = loop.cycle();
      n = counter.count();
    }
    ++cycles;
    if (e->events().total() == events_before) {
      ++quiet_cycles;
      quiet_allocations += n;
    } else {
      ++event_cycles;
      event_allocations += n;
    }
  } while (r.code == StatusCode::Working && cycles < 20000);
  ASSERT_EQ(r.code, StatusCode::Finished) << r.reason;
  EXPECT_EQ(cycles, 12184);
  EXPECT_GT(e->events().total(), 5u);  // the grasp, its answer, convergences, the release, ...
  EXPECT_GT(e->transitions().total(), 5u);
  EXPECT_GT(quiet_cycles, 12000);
  EXPECT_GE(event_cycles, 4);  // the grasp, the pull, the release, the stop
  EXPECT_EQ(quiet_allocations, 0u) << "over " << quiet_cycles << " cycles without events";
  EXPECT_EQ(event_allocations, 0u) << "over " << event_cycles << " cycles with events";
}

}  // namespace
}  // namespace itasc::runtime
