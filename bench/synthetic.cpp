#include "synthetic.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

namespace itasc::bench {

namespace {

namespace fs = std::filesystem;

fs::path& bench_root() {
  static fs::path root;
  return root;
}
void remove_bench_root() {
  std::error_code ec;
  if (!bench_root().empty()) fs::remove_all(bench_root(), ec);
}

std::string fresh_folder(const std::string& name) {
  if (bench_root().empty()) {
    bench_root() = fs::temp_directory_path() / ("itasc_bench_" + std::to_string(::getpid()));
    std::atexit(remove_bench_root);  // the generated applications go with the program
  }
  const fs::path dir = bench_root() / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

void write(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  if (!f) throw std::runtime_error("cannot write " + path);
}

// An arm link's frame for level l of an application with k arms: its tip, wrist, elbow.
std::string level_frame(int level, int arms) {
  const int arm = level % arms;
  static const char* which[] = {"tip", "l5", "l3"};
  return "arm" + std::to_string(arm) + "_" + which[(level / arms) % 3];
}

const char* kIdentity =
    "M = Rotation{X_x=1, Y_x=0, Z_x=0, X_y=0, Y_y=1, Z_y=0, X_z=0, Y_z=0, Z_z=1}";

}  // namespace

std::string errors_of(const Diagnostics& d) {
  std::string out;
  for (const Diagnostic& x : d.items())
    if (x.severity == Severity::Error) out += format_line(x) + "\n";
  return out;
}

std::string synthetic_urdf(int arms) {
  std::ostringstream u;
  u.precision(17);
  u << "<?xml version=\"1.0\"?>\n<robot name=\"synthetic_" << synthetic_joints(arms) << "\">\n";
  u << "  <link name=\"base\"/>\n";
  auto joint = [&](const std::string& name, const std::string& parent, const std::string& child,
                   const std::string& xyz, double yaw, const char* axis) {
    u << "  <link name=\"" << child << "\"/>\n";
    u << "  <joint name=\"" << name << "\" type=\"" << (axis ? "revolute" : "fixed") << "\">\n"
      << "    <parent link=\"" << parent << "\"/><child link=\"" << child << "\"/>\n"
      << "    <origin xyz=\"" << xyz << "\" rpy=\"0 0 " << yaw << "\"/>\n";
    if (axis)
      u << "    <axis xyz=\"" << axis << "\"/>\n"
        << "    <limit lower=\"-2.6\" upper=\"2.6\" velocity=\"2.0\" effort=\"100\"/>\n";
    u << "  </joint>\n";
  };
  std::vector<std::pair<std::string, double>> initial;
  for (int t = 1; t <= arms; ++t) {
    const std::string name = "torso" + std::to_string(t);
    joint(name + "_joint", t == 1 ? "base" : "torso" + std::to_string(t - 1), name, "0 0 0.08", 0.0,
          t % 2 ? "0 0 1" : "0 1 0");
    initial.emplace_back(name + "_joint", 0.1 * std::sin(1.3 * t));
  }
  const char* axes[] = {"0 0 1", "0 1 0", "0 1 0", "1 0 0", "0 1 0", "1 0 0"};
  const char* offsets[] = {"0 0 0.02", "0.1 0 0", "0.25 0 0", "0.2 0 0", "0.05 0 0", "0.05 0 0"};
  // Bent at the shoulder and the elbow, away from the stretched-arm singularity and the limits.
  const double bend[] = {0.0, -0.4, 1.2, 0.3, -0.8, 0.2};
  for (int a = 0; a < arms; ++a) {
    const std::string arm = "arm" + std::to_string(a);
    std::string parent = "torso" + std::to_string(a + 1);
    for (int j = 0; j < 6; ++j) {
      const std::string child = arm + "_l" + std::to_string(j + 1);
      joint(arm + "_joint" + std::to_string(j + 1), parent, child, offsets[j],
            j == 0 ? 2.0 * M_PI * a / arms : 0.0, axes[j]);
      initial.emplace_back(arm + "_joint" + std::to_string(j + 1),
                           bend[j] + 0.2 * std::sin(0.7 * a + j));
      parent = child;
    }
    joint(arm + "_tip_joint", parent, arm + "_tip", "0.1 0 0", 0.0, nullptr);
  }
  u << "  <initial_configuration>\n";
  for (const auto& [name, v] : initial)
    u << "    <position joint=\"" << name << "\" value=\"" << v << "\"/>\n";
  u << "  </initial_configuration>\n</robot>\n";
  return u.str();
}

std::string synthetic_generator(int level) { return "g" + std::to_string(level); }

std::string write_synthetic_app(int arms, int levels, bool hqp) {
  const int n = synthetic_joints(arms);
  const std::string dir = fresh_folder("n" + std::to_string(n) + "_L" + std::to_string(levels) +
                                       (hqp ? "_hqp" : "_wdls"));
  write(dir + "/robot.urdf", synthetic_urdf(arms));
  std::ostringstream a;
  a << "-- Synthetic scaling case (bench/synthetic.hpp): " << n << " joints, " << levels
    << " levels of one 6-row task each.\nreturn Application {\n  name = 'scaling',\n"
    << "  setpoint_generators = {\n";
  for (int l = 0; l < levels; ++l)
    a << "    SetpointGenerator{name = \"" << synthetic_generator(l)
      << "\", type = \"trajectory_generators::nAxesGeneratorPos\", task = \"t" << l << "\",\n"
      << "      config = {{max_vel = 0.1, max_acc = 0.5, relative = true,\n"
      << "                 target = {0.05, -0.03, 0.04, 0.1, -0.1, 0.05}}}},\n";
  a << "  },\n  drivers = { Driver{name = \"driver\", type = \"itasc::SimulationDriver\", robot = "
       "\"robot\"} },\n"
    << "  itasc = iTASC {\n    name = 'scaling_task',\n"
    << "    robots = { Robot{name = \"robot\", type = \"itasc::panda\", config = {{urdf = "
       "\"file://robot.urdf\"}}} },\n"
    << "    objects = { Object{name = \"goal\", type = \"iTaSC::FixedObject\"} },\n"
    << "    scene = {\n"
    << "      SceneElement{robot = \"robot\", location = Frame{" << kIdentity
    << ", p = Vector{X=0, Y=0, Z=0}}},\n"
    << "      SceneElement{object = \"goal\", location = Frame{" << kIdentity
    << ", p = Vector{X=1, Y=0, Z=0}}}},\n"
    << "    task_settings = {\n";
  for (int l = 0; l < levels; ++l)
    a << "      TaskSetting{task = \"t" << l << "\", weight = 1.0, priority = " << l + 1
      << ", o1 = \"goal.handle\", o2 = \"robot." << level_frame(l, arms) << "\"},\n";
  a << "    },\n    solver = Solver{name = \"Solver\", type = \""
    << (hqp ? "itasc::HQPVelSolver" : "iTaSC::WDLSPriorVelSolver") << "\"},\n"
    << "    tasks = {\n";
  for (int l = 0; l < levels; ++l)
    a << "      Task{name = \"t" << l << "\",\n"
      << "        vkc = VKC{type = \"iTaSC::VKC_sixDof\", config = {{chain = {\"TransX\", "
         "\"TransY\", "
         "\"TransZ\", \"RotX\", \"RotY\", \"RotZ\"}}}},\n"
      << "        cc = CC{type = \"iTaSC::CC_sixDof_pff\", config = {{Kp = 2.0, W = 1.0}}}},\n";
  a << "    }}}\n";
  write(dir + "/app.lua", a.str());
  return dir + "/app.lua";
}

std::string synthetic_level_frame(int level, int arms) { return level_frame(level, arms); }

std::string write_two_pr2_app() {
  const std::string dir = fresh_folder("two_pr2");
  const fs::path ex = fs::path(ITASC_SOURCE_DIR) / "examples" / "02_open_drawer";
  for (const char* f :
       {"pr2robot.cpf", "VKC_sixDof.cpf", "CC_sixDof_pff.cpf", "CC_PDFJoints.cpf",
        "approach_traj_gen.cpf", "desired_jnt_config.cpf", "open_drawer_traj_gen.cpf"})
    fs::copy_file(ex / f, fs::path(dir) / f, fs::copy_options::overwrite_existing);
  std::ostringstream a;
  a << "-- Two PR2s, each before its own cupboard (bench/synthetic.hpp): the drawer example's "
       "tasks "
       "twice.\nreturn Application {\n  name = 'two_drawers',\n  setpoint_generators = {\n";
  for (const char* r : {"a", "b"}) {
    a << "    SetpointGenerator{name = \"approach_" << r
      << "\", type = \"trajectory_generators::nAxesGeneratorPos\", config = "
         "{\"file://approach_traj_gen.cpf\"}, task = \"pull_"
      << r << "\"},\n"
      << "    SetpointGenerator{name = \"pull_out_" << r
      << "\", type = \"trajectory_generators::nAxesGeneratorPos\", config = "
         "{\"file://open_drawer_traj_gen.cpf\"}, task = \"open_"
      << r << "\"},\n"
      << "    SetpointGenerator{name = \"posture_" << r
      << "\", type = \"trajectory_generators::SimpleGenerator6D\", config = "
         "{\"file://desired_jnt_config.cpf\"}, task = \"keep_"
      << r << "\"},\n";
  }
  a << "  },\n  drivers = { Driver{name = \"driver\", type = \"itasc::SimulationDriver\", robot = "
       "\"pr2_a\"} },\n"
    << "  itasc = iTASC {\n    name = 'two_drawers_task',\n    robots = {\n";
  for (const char* r : {"a", "b"})
    a << "      Robot{name = \"pr2_" << r
      << "\", type = \"iTaSC::pr2Robot\", config = {\"file://pr2robot.cpf\"}},\n";
  a << "    },\n    objects = {\n";
  for (const char* r : {"a", "b"})
    a << "      Object{name = \"drawer_" << r << "\", type = \"itasc::Cupboard\"},\n";
  a << "    },\n    scene = {\n";
  for (const auto& [r, y] : {std::pair{"a", 0.0}, std::pair{"b", 3.0}}) {
    a << "      SceneElement{robot = \"pr2_" << r << "\", location = Frame{" << kIdentity
      << ", p = Vector{X=0, Y=" << y << ", Z=0}}},\n"
      << "      SceneElement{object = \"drawer_" << r << "\", location = Frame{" << kIdentity
      << ", p = Vector{X=0.8, Y=" << y << ", Z=0}}},\n";
  }
  a << "    },\n    task_settings = {\n";
  for (const char* r : {"a", "b"}) {
    const std::string g = std::string("pr2_") + r + ".r_gripper_tool_frame";
    a << "      TaskSetting{task = \"pull_" << r << "\", weight = 1.0, priority = 1, o1 = \"drawer_"
      << r << ".handle\", o2 = \"" << g << "\"},\n"
      << "      TaskSetting{task = \"open_" << r << "\", weight = 1.0, priority = 1, o1 = \"drawer_"
      << r << ".cupboard\", o2 = \"" << g << "\"},\n"
      << "      TaskSetting{task = \"limits_" << r
      << "\", weight = 1.0, priority = 2, robot = \"pr2_" << r << "\"},\n"
      << "      TaskSetting{task = \"keep_" << r << "\", weight = 1.0, priority = 3, robot = \"pr2_"
      << r << "\"},\n";
  }
  a << "    },\n    solver = Solver{name = \"Solver\", type = \"iTaSC::WDLSPriorVelSolver\"},\n"
    << "    tasks = {\n";
  for (const char* r : {"a", "b"}) {
    a << "      Task{name = \"pull_" << r
      << "\", vkc = VKC{type = \"iTaSC::VKC_sixDof\", config = {\"file://VKC_sixDof.cpf\", {chain "
         "= "
         "{\"TransZ\", \"RotZ\", \"TransX\", \"RotX\", \"RotY\", \"RotZ\"}}}},\n"
      << "        cc = CC{type = \"iTaSC::CC_sixDof_pff\", config = "
         "{\"file://CC_sixDof_pff.cpf\"}}},\n"
      << "      Task{name = \"open_" << r
      << "\", vkc = VKC{type = \"iTaSC::VKC_sixDof\", config = {\"file://VKC_sixDof.cpf\", {chain "
         "= "
         "{\"TransX\", \"TransY\", \"TransZ\", \"RotX\", \"RotY\", \"RotZ\"}}}},\n"
      << "        cc = CC{type = \"iTaSC::CC_sixDof_pff\", config = {\"file://CC_sixDof_pff.cpf\", "
         "{Kp = "
         "5.0, position_tolerance = 0.002}}}},\n"
      << "      Task{name = \"limits_" << r
      << "\", cc = CC{type = \"itasc::JointLimitAvoidance\", config = {{margin = 0.15, Kp = "
         "2.0}}}},\n"
      << "      Task{name = \"keep_" << r
      << "\", cc = CC{type = \"iTaSC::CC_PDFJoints\", config = {\"file://CC_PDFJoints.cpf\"}}},\n";
  }
  a << "    }}}\n";
  write(dir + "/app.lua", a.str());
  return dir + "/app.lua";
}

}  // namespace itasc::bench
