// Robustness of the checks `itasc check` makes, beyond the golden corpus (tests/corpus/robust_*):
// sizes the dense solver cannot hold are diagnostics with the limit said, NaN and infinity are
// refused by every property range check (inline Lua values reach them unparsed), and a statechart
// asking for a priority no int can hold is told so with the number it gave.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "itasc/core/diagnostic.hpp"
#include "itasc/runtime/properties.hpp"

namespace itasc {
namespace {

namespace fs = std::filesystem;

struct CliRun {
  std::string out;
  int status = -1;
};

CliRun itasc_cli(const std::string& args) {
  CliRun r;
  const char* bin = std::getenv("ITASC_BINARY");
  if (bin == nullptr) return r;
  FILE* p = popen((std::string(bin) + " " + args + " 2>&1").c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  std::size_t n = 0;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;  // a signal (abort: 134) is not an exit
  return r;
}

// A scratch folder with the files of one model, removed at the end of the test.
class ScratchModel : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_NE(std::getenv("ITASC_BINARY"), nullptr);
    dir_ = fs::temp_directory_path() /
           ("itasc-robust-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return (dir_ / name).string();
  }
  fs::path dir_;
};

const char* kOneRobotApp = R"(return Application {
  name = 'limits',
  drivers = { Driver{name = "driver", type = "itasc::SimulationDriver", robot = "arm"}},
  itasc = iTASC {
    name = 'limits_task',
    robots = { Robot{name = "arm", type = "itasc::panda", config = {{urdf = "file://arm.urdf"}}} },
    scene = {
      SceneElement{robot = "arm",
        location = Frame{
          M = Rotation{X_x=1, Y_x=0, Z_x=0, X_y=0, Y_y=1, Z_y=0, X_z=0, Y_z=0, Z_z=1},
          p = Vector{X=0.0, Y=0.0, Z=0.0}}}},
    task_settings = {TaskSetting{task = "keep", weight = 1.0, priority = 1, robot = "arm"}},
    solver = Solver{name = "Solver", type = "iTaSC::WDLSPriorVelSolver"},
    tasks = {Task{name = "keep", cc = CC{type = "iTaSC::CC_PDFJoints"}}}}}
)";

std::string chain_urdf(int joints) {
  std::ostringstream x;
  x << "<robot name=\"arm\">\n";
  for (int i = 0; i <= joints; ++i) x << "<link name=\"l" << i << "\"/>\n";
  for (int i = 0; i < joints; ++i) {
    x << "<joint name=\"j" << i << "\" type=\"revolute\"><parent link=\"l" << i
      << "\"/><child link=\"l" << i + 1
      << "\"/><origin xyz=\"0 0 0.01\"/><axis xyz=\"0 1 0\"/>"
         "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n";
  }
  x << "</robot>\n";
  return x.str();
}

TEST_F(ScratchModel, MoreJointsThanTheSolverHoldsIsADiagnosticWithTheLimit) {
  write("arm.urdf", chain_urdf(20000));  // a chain of 20 000 links used to exhaust the memory
  const std::string app = write("app.lua", kOneRobotApp);
  const CliRun r = itasc_cli("check " + app);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(
      r.out.find(app + ":6: err@ app.itasc.robots[1]: the robots have 20000 moving joints, above "
                       "the limit of 1000 (the dense solver's matrices grow with their square)\n"),
      std::string::npos)
      << r.out;
}

TEST_F(ScratchModel, AThousandJointsAreStillAccepted) {
  write("arm.urdf", chain_urdf(1000));
  const std::string app = write("app.lua", kOneRobotApp);
  const CliRun r = itasc_cli("check " + app);
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(r.out, app + ": 0 errors, 0 warnings\n");
}

TEST_F(ScratchModel, APriorityNoIntHoldsIsNamedAsGivenNotWrapped) {
  // A statechart moves a task to priority 1e300: the cast to int printed -2147483648.
  std::string app = kOneRobotApp;
  app.replace(app.find("  drivers"), 0, "  fsm = FSM{fsm = \"file://supervisor.lua\"},\n");
  write("arm.urdf", chain_urdf(3));
  const std::string file = write("app.lua", app);
  write("supervisor.lua", R"(return rfsm.state{
  external_events = {'e_stop', 'e_emergency'},
  moved = rfsm.state{entry = function() itasc.set_priority("keep", 1e300) end},
  rfsm.transition{src = 'initial', tgt = 'moved'},
}
)");
  const CliRun r = itasc_cli("run " + file + " --duration 0.005 --quiet");
  EXPECT_NE(r.out.find((dir_ / "supervisor.lua").string() +
                       ":3: err@ root.moved.entry: itasc.set_priority: priority 1e+300 is not a "
                       "level of this model (levels: 1)\n"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("-2147483648"), std::string::npos) << r.out;
}

// ---- every range check refuses NaN and infinity ---------------------------------------------

using runtime::PropertyNode;
using runtime::PropertySource;
using runtime::PropertySpec;
using runtime::ValueType;

PropertyNode real(const std::string& name, double v, int line) {
  PropertyNode n;
  n.name = name;
  n.type = "number";
  n.kind = PropertyNode::Kind::Real;
  n.real = v;
  n.where = {"app.lua", line, 0};
  return n;
}

std::string check_one(const PropertySpec& spec, PropertyNode node) {
  PropertySource src;
  src.origin = "inline table";
  src.model_path = "app.itasc.tasks[1].cc.config[1]";
  src.properties.push_back(std::move(node));
  runtime::SizeContext sizes;
  sizes.set("n_outputs", 3);
  Diagnostics d;
  (void)runtime::check_config(std::span(&spec, 1), std::span(&src, 1), sizes, "Test", "p", d);
  std::string out;
  for (const Diagnostic& x : d.items()) out += format_line(x) + "\n";
  return out;
}

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(PropertyRanges, NanAndInfinityFailEveryKindOfValue) {
  const std::string at = "app.lua:7: err@ app.itasc.tasks[1].cc.config[1].";
  // A scalar, with and without bounds (a bound used to be the only test, and nan passes both).
  EXPECT_EQ(check_one(PropertySpec("gain", ValueType::Real), real("gain", kNan, 7)),
            at + "gain: property 'gain': number value=nan is not a number\n");
  EXPECT_EQ(check_one(PropertySpec("gain", ValueType::Real).at_least(0), real("gain", kInf, 7)),
            at + "gain: property 'gain': number value=inf is not finite\n");
  EXPECT_EQ(check_one(PropertySpec("gain", ValueType::Real).at_most(0), real("gain", -kInf, 7)),
            at + "gain: property 'gain': number value=-inf is not finite\n");
  // An array element, and a scalar broadcast to the array.
  PropertyNode array;
  array.name = "W";
  array.kind = PropertyNode::Kind::Array;
  array.where = {"app.lua", 7, 0};
  array.children = {real("", 1, 7), real("", kNan, 7), real("", 1, 7)};
  const PropertySpec w = PropertySpec("W", ValueType::RealArray)
                             .sized(runtime::ArraySize::by("n_outputs"))
                             .broadcasts();
  EXPECT_EQ(check_one(w, array),
            at + "W: property 'W' element [2]: number value=nan is not a number\n");
  EXPECT_EQ(check_one(w, real("W", kInf, 7)),
            at + "W: property 'W': number value=inf is not finite\n");
  // A member of a map of named numbers (initial positions, joint weights).
  PropertyNode map;
  map.name = "initial";
  map.kind = PropertyNode::Kind::Struct;
  map.where = {"app.lua", 7, 0};
  map.children = {real("elbow", -kInf, 7)};
  EXPECT_EQ(check_one(PropertySpec("initial", ValueType::RealMap), map),
            at + "initial: property 'initial' member 'elbow': number value=-inf is not finite\n");
  // A finite value at the bound still passes.
  EXPECT_EQ(check_one(PropertySpec("gain", ValueType::Real).at_least(0), real("gain", 0.0, 7)), "");
}

TEST(PropertyRanges, ACpfFileCannotWriteThemEither) {
  for (const char* v : {"nan", "inf", "-inf", "1e400"}) {
    Diagnostics d;
    const std::string text =
        std::string("<properties>\n<simple name=\"Kp\" type=\"double\"><value>") + v +
        "</value></simple>\n</properties>\n";
    const auto src = runtime::parse_cpf(text, "cc.cpf", "app.itasc.tasks[1].cc.config[1]", d);
    ASSERT_TRUE(src.has_value());
    EXPECT_TRUE(src->properties.empty()) << v;
    ASSERT_EQ(d.size(), 1u) << v;
    EXPECT_EQ(format_line(d.items()[0]),
              std::string("cc.cpf:2: err@ app.itasc.tasks[1].cc.config[1].Kp: value '") + v +
                  "' of property 'Kp' is not a double")
        << v;
  }
}

}  // namespace
}  // namespace itasc
