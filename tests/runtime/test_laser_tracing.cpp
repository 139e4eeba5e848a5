// Acceptance of examples/06_youbot_laser_tracing (issue 14), measured from the log of `itasc run`
// with the youBot's kinematics of our own (robots/youbot.urdf, the laser's offset as the model
// writes it): after the approach the laser's spot on the floor follows the commanded Lissajous
// point within 1 mm RMS and 3 mm at worst over two full periods, the base drives, no joint leaves
// its limits or exceeds its acceleration limit, and the application ends in its final state. And
// `itasc check` says what is wrong, where, in models that get the new component types wrong.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "itasc/core/diagnostic.hpp"
#include "itasc/core/source.hpp"
#include "itasc/kinematics/model.hpp"
#include "itasc/runtime/properties.hpp"
#include "support.hpp"

namespace itasc::runtime {
namespace {

namespace fs = std::filesystem;

const std::string kApp = "examples/06_youbot_laser_tracing/app.lua";

struct Log {
  std::map<std::string, std::size_t> column;
  std::vector<std::vector<std::string>> rows;
  std::size_t col(const std::string& name) const {
    const auto it = column.find(name);
    if (it == column.end()) ADD_FAILURE() << "no column " << name;
    return it == column.end() ? 0 : it->second;
  }
  double num(std::size_t row, const std::string& name) const {
    return std::strtod(rows[row][col(name)].c_str(), nullptr);
  }
  const std::string& text(std::size_t row, const std::string& name) const {
    return rows[row][col(name)];
  }
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

// `itasc <args>` in the source tree; its exit status and output, and the log when asked for.
int itasc(const std::string& args, const std::string& tag, std::string& output, Log* log) {
  const fs::path dir = fs::temp_directory_path();
  const std::string stem = "itasc_" + std::to_string(getpid()) + "_" + tag;
  const std::string log_file = (dir / (stem + ".csv")).string();
  const std::string out = (dir / (stem + ".out")).string();
  const std::string cmd = itasc::testing::itasc_binary() + " " + args +
                          (log ? " --log " + log_file : std::string()) + " > " + out + " 2>&1";
  const int status = std::system(cmd.c_str());
  output = read_file(out).value_or("");
  fs::remove(out);
  if (log) {
    std::ifstream in(log_file);
    std::string line;
    std::getline(in, line);
    const std::vector<std::string> header = split(line);
    for (std::size_t i = 0; i < header.size(); ++i) log->column[header[i]] = i;
    while (std::getline(in, line)) log->rows.push_back(split(line));
    fs::remove(log_file);
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The figure as lissajous.cpf gives it, read with the project's reader of property files.
struct Figure {
  double A = 0, B = 0, a = 0, b = 0, phase = 0, ramp = 0;
  long long periods = 0;
};
Figure read_figure(const std::string& cpf) {
  Diagnostics d;
  const auto src = read_cpf(cpf, "lissajous", d);
  EXPECT_TRUE(src) << itasc::testing::rendered(d);
  Figure f;
  if (!src) return f;
  for (const PropertyNode& n : src->properties) {
    if (n.name == "amplitude") f.A = n.children.at(0).real, f.B = n.children.at(1).real;
    if (n.name == "frequency") f.a = n.children.at(0).real, f.b = n.children.at(1).real;
    if (n.name == "phase") f.phase = n.real;
    if (n.name == "ramp_time") f.ramp = n.real;
    if (n.name == "periods") f.periods = n.integer;
  }
  return f;
}

TEST(LaserTracing, TheSpotFollowsTheLissajousFigureWithTheBaseDriving) {
  Log log;
  std::string out;
  ASSERT_EQ(itasc("run " + kApp, "laser", out, &log), 0) << out;
  ASSERT_GT(log.rows.size(), 10000u) << out;
  const Figure fig = read_figure("examples/06_youbot_laser_tracing/lissajous.cpf");
  ASSERT_GT(fig.A, 0.0);
  // The figure's period: 3:2 at 1.5 and 1 rad/s closes after 4 pi s.
  const double T = 4.0 * M_PI;
  ASSERT_NEAR(fig.a / fig.b, 1.5, 1e-12);

  // Tracing starts with the cycle the iTaSC level enters `tracing`.
  std::size_t start = 0;
  for (std::size_t i = 0; i < log.rows.size() && start == 0; ++i) {
    if (log.text(i, "state[itasc]") == "root.running.tracing") start = i;
  }
  ASSERT_GT(start, 0u) << out;
  const double dt = log.num(1, "time") - log.num(0, "time");
  const double t0 = log.num(start, "time");

  // Our own kinematics: the youBot at the origin, the laser 5 cm beyond arm_link_5 turned by pi
  // about y (its -z is the beam), the floor's frame at (0.7, 0, 0), z up.
  Diagnostics d;
  const auto yb = kinematics::load_urdf_file(itasc::testing::source_path("robots/youbot.urdf"), d);
  ASSERT_TRUE(yb) << itasc::testing::rendered(d);
  kinematics::Data data(*yb);
  const int flange = *yb->frame_index("arm_link_5");
  Eigen::Isometry3d laser_offset = Eigen::Isometry3d::Identity();
  laser_offset.translation() << 0, 0, 0.05;
  laser_offset.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const std::vector<std::string> names = yb->q_names();
  const auto laser_at = [&](std::size_t row) {
    Eigen::VectorXd q(yb->nq());
    for (int j = 0; j < yb->nq(); ++j) q[j] = log.num(row, "q[youbot." + names[j] + "]");
    EXPECT_TRUE(kinematics::forward_kinematics(*yb, data, q).ok());
    return Eigen::Isometry3d(kinematics::frame_pose(data, flange) * laser_offset);
  };
  const auto spot_at = [&](std::size_t row) {
    const Eigen::Isometry3d L = laser_at(row);
    const Eigen::Vector3d beam = -L.linear().col(2);
    EXPECT_LT(beam.z(), -0.1) << "the beam does not reach the floor at row " << row;
    const Eigen::Vector3d s = L.translation() + (-L.translation().z() / beam.z()) * beam;
    return Eigen::Vector2d(s.x() - 0.7, s.y());
  };

  // Reached before tracing: the spot on the figure's first point (-A, 0), the beam down.
  const Eigen::Vector2d first = spot_at(start);
  EXPECT_LT((first - Eigen::Vector2d(-fig.A, 0.0)).norm(), 0.002);
  EXPECT_LT(std::acos(std::clamp(laser_at(start).linear().col(2).z(), -1.0, 1.0)), 0.02);

  // The commanded point (the log's setpoint of the tracing task) is the figure itself: between
  // the ramps, x = A sin(a tau + delta), y = B sin(b tau), tau half a ramp behind the time since
  // the generator started (found to within the cycle it started in).
  const std::size_t from = start + static_cast<std::size_t>(std::ceil(fig.ramp / dt)) + 1;
  const std::size_t to = start + static_cast<std::size_t>(std::floor((fig.ramp + 2.0 * T) / dt));
  ASSERT_LT(to, log.rows.size()) << "the run ends before two full periods";
  double best = INFINITY;
  for (const double lag : {-dt, 0.0, dt}) {
    double worst = 0.0;
    for (std::size_t i = from; i <= to; i += 10) {
      const double tau = log.num(i, "time") - (t0 + lag) - fig.ramp / 2;
      worst = std::max({worst,
                        std::abs(log.num(i, "cartesian_tracing.y_d[1]") -
                                 fig.A * std::sin(fig.a * tau + fig.phase)),
                        std::abs(log.num(i, "cartesian_tracing.y_d[2]") - fig.B * std::sin(fig.b * tau))});
    }
    best = std::min(best, worst);
  }
  EXPECT_LT(best, 1e-6) << "the setpoint is not the figure of lissajous.cpf";

  // The spot against the commanded point, over two full periods after the ramp.
  double sum2 = 0.0, worst = 0.0;
  std::size_t n = 0;
  for (std::size_t i = from; i <= to; ++i) {
    const Eigen::Vector2d cmd(log.num(i, "cartesian_tracing.y_d[1]"),
                              log.num(i, "cartesian_tracing.y_d[2]"));
    const double e = (spot_at(i) - cmd).norm();
    sum2 += e * e;
    worst = std::max(worst, e);
    ++n;
  }
  const double rms = std::sqrt(sum2 / static_cast<double>(n));
  EXPECT_LT(rms, 0.001);
  EXPECT_LT(worst, 0.003);

  // The base drives: it covers a good part of the figure in both directions.
  double x_lo = INFINITY, x_hi = -INFINITY, y_lo = INFINITY, y_hi = -INFINITY;
  for (std::size_t i = from; i <= to; ++i) {
    x_lo = std::min(x_lo, log.num(i, "q[youbot.base_x_joint]"));
    x_hi = std::max(x_hi, log.num(i, "q[youbot.base_x_joint]"));
    y_lo = std::min(y_lo, log.num(i, "q[youbot.base_y_joint]"));
    y_hi = std::max(y_hi, log.num(i, "q[youbot.base_y_joint]"));
  }
  EXPECT_GT(x_hi - x_lo, 0.2);
  EXPECT_GT(y_hi - y_lo, 0.2);

  // Joint limits (the simulation never had to clamp) and acceleration limits at every cycle
  // (the documented default: the velocity limit reached in 0.1 s).
  double margin = INFINITY, accel_ratio = 0.0;
  for (int j = 0; j < yb->nq(); ++j) {
    const double lo = yb->lower_limits()[j], hi = yb->upper_limits()[j];
    const double amax = 10.0 * yb->velocity_limits()[j];
    const std::string q = "q[youbot." + names[j] + "]", qd = "qdot[youbot." + names[j] + "]";
    for (std::size_t i = 0; i < log.rows.size(); ++i) {
      const double v = log.num(i, q);
      ASSERT_TRUE(v >= lo && v <= hi) << q << " = " << v << " at row " << i;
      if (std::isfinite(lo)) margin = std::min({margin, v - lo, hi - v});
      if (i > 0 && std::isfinite(amax)) {
        accel_ratio = std::max(accel_ratio, std::abs(log.num(i, qd) - log.num(i - 1, qd)) / dt / amax);
      }
    }
  }
  EXPECT_EQ(log.num(log.rows.size() - 1, "clamps"), 0.0);
  EXPECT_LE(accel_ratio, 1.0 + 1e-9);

  // The figure drawn its periods, the application in its final state.
  EXPECT_EQ(log.text(log.rows.size() - 1, "state[itasc]"), "root.stopped");
  EXPECT_EQ(log.text(log.rows.size() - 1, "state[application]"), "root.stopped");
  EXPECT_NE(out.find("completed: laser_tracing reached its final state root.stopped"),
            std::string::npos)
      << out;
  std::printf(
      "[ measured ] laser tracing: at the start point at t=%.3f s within %.3f mm; spot vs "
      "commanded point over two periods: RMS %.4f mm, worst %.4f mm; base travel %.3f m (x) "
      "%.3f m (y); closest joint to a limit %.4f; largest acceleration %.3f of its limit; "
      "root.stopped at t=%.3f s\n",
      t0, (first - Eigen::Vector2d(-fig.A, 0.0)).norm() * 1e3, rms * 1e3, worst * 1e3, x_hi - x_lo,
      y_hi - y_lo, margin, accel_ratio, log.num(log.rows.size() - 1, "time"));
}

TEST(LaserTracing, ModelLinesAreAtMostHalfThePapers97) {
  std::string out;
  const std::string cmd = "sh " + itasc::testing::source_path("scripts/model_lines.sh") + " " +
                          itasc::testing::source_path("examples/06_youbot_laser_tracing");
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  char buf[64];
  while (std::fgets(buf, sizeof buf, p) != nullptr) out += buf;
  ASSERT_EQ(pclose(p), 0);
  const int lines = std::atoi(out.c_str());
  EXPECT_GT(lines, 0);
  EXPECT_LE(lines, 97 / 2);
  std::printf("[ measured ] laser tracing: %d model lines (the paper: 97)\n", lines);
}

// `itasc check` on copies of the example with one mistake each: the message, the file and line,
// and the help, as a user sees them.
std::string check(const itasc::testing::ModelCopy& m, const std::string& tag) {
  std::string out;
  EXPECT_EQ(itasc("check " + m.path("app.lua"), tag, out, nullptr), 1) << out;
  return out;
}

TEST(LaserTracingCheck, AConstrainedNameNotInTheChain) {
  itasc::testing::ModelCopy m("examples/06_youbot_laser_tracing", "laser_check_name");
  ASSERT_EQ(m.replace("app.lua", "constrained = {\"TransX\", \"TransY\"}",
                      "constrained = {\"TransX\", \"TransW\"}"),
            1);
  const std::string out = check(m, "laser_check_name");
  EXPECT_NE(out.find(m.path("app.lua") + ":33: err@ app.itasc.tasks[2].cc.config[1].constrained: "
                                         "'TransW' is not a feature coordinate of the task's VKC "
                                         "(chain: TransX TransY RotZ RotX RotY TransZ)"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("help: did you mean 'TransX'?"), std::string::npos) << out;
}

TEST(LaserTracingCheck, AnIndexBeyondTheChainAndBothWaysAtOnce) {
  itasc::testing::ModelCopy m("examples/06_youbot_laser_tracing", "laser_check_index");
  ASSERT_EQ(m.replace("app.lua", "constrained = {\"TransX\", \"TransY\"}", "indices = {1, 7}"), 1);
  EXPECT_NE(check(m, "laser_check_index")
                .find(":33: err@ app.itasc.tasks[2].cc.config[1].indices: index 7 is not a feature "
                      "coordinate of the task's VKC, which has 6 (1 to 6)"),
            std::string::npos);
}

TEST(LaserTracingCheck, AFrameOnALinkTheUrdfDoesNotHave) {
  itasc::testing::ModelCopy m("examples/06_youbot_laser_tracing", "laser_check_link");
  ASSERT_EQ(m.replace("app.lua", "link = \"arm_link_5\"", "link = \"arm_lnk_5\""), 1);
  const std::string out = check(m, "laser_check_link");
  EXPECT_NE(out.find(":25: err@ app.itasc.robots[1].config[1].frames.laser.link: no link "
                     "'arm_lnk_5' in "),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("help: did you mean 'arm_link_5'?"), std::string::npos) << out;
}

TEST(LaserTracingCheck, AMisspeltModelDefinedFrame) {
  itasc::testing::ModelCopy m("examples/06_youbot_laser_tracing", "laser_check_o2");
  ASSERT_EQ(m.replace("app.lua", "o2 = \"youbot.laser\"", "o2 = \"youbot.lazer\""), 1);
  const std::string out = check(m, "laser_check_o2");
  EXPECT_NE(out.find("err@ app: failed to resolve TaskSetting.o2: youbot.lazer"), std::string::npos)
      << out;
  EXPECT_NE(out.find("help: did you mean 'youbot.laser'?"), std::string::npos) << out;
}

TEST(LaserTracingCheck, FrequenciesWithoutACommonPeriod) {
  itasc::testing::ModelCopy m("examples/06_youbot_laser_tracing", "laser_check_freq");
  ASSERT_EQ(m.replace("lissajous.cpf", "<value>1.5</value>", "<value>1.41421356</value>"), 1);
  const std::string out = check(m, "laser_check_freq");
  EXPECT_NE(out.find(m.path("lissajous.cpf") +
                     ":8: err@ app.setpoint_generators[2].config[1].frequency: frequencies "
                     "1.414214 and 1.000000 rad/s have no common period (their ratio is no "
                     "fraction p/q with q <= 100): the figure never closes"),
            std::string::npos)
      << out;
}

TEST(LaserTracingCheck, ACartesianGeneratorOnAJointTask) {
  itasc::testing::ModelCopy m("examples/06_youbot_laser_tracing", "laser_check_cart");
  ASSERT_EQ(m.replace("app.lua", "task = \"reach_start\",", "task = \"hold_joints\","), 1);
  ASSERT_EQ(m.replace("app.lua", "target = {-0.3, 0, 0, 0, 0, 0.2}", "target = {0, 0, 0, 3, 1.4, -0.8, 2.9, 2.9}"), 1);
  const std::string out = check(m, "laser_check_cart");
  EXPECT_NE(out.find("err@ app.setpoint_generators[1].task: "
                     "trajectory_generators::CartesianGeneratorPos moves o2 relative to o1, but "
                     "the task it feeds has no VKC (a joint-space task)"),
            std::string::npos)
      << out;
}

}  // namespace
}  // namespace itasc::runtime
