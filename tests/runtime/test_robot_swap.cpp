// Paper section VI: an application moves to another robot with few edits (13 for PR2 -> youBot
// there). The drawer application on a Franka Panda, made at test time from examples/02_open_drawer
// by the edits of tests/variants/panda.txt; the test counts the changed lines (at most 5) and
// judges the run from its log with the PR2 example's acceptance: the tool frame on the handle at
// the grasp, the drawer grasped and pulled at least 0.30 m open with the tool on the handle, no
// joint outside its limits, the final state reached.
#include <gtest/gtest.h>
#include <unistd.h>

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
#include "support.hpp"

namespace itasc::runtime {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

// Lines of `file` that differ between the shipped example and the copy; -1 when the number of
// lines differs (then the count would not be a count of edits).
int changed_lines(const std::string& file, const itasc::testing::ModelCopy& copy) {
  std::istringstream a(read_file(itasc::testing::source_path("examples/02_open_drawer/" + file))
                           .value_or("")),
      b(read_file(copy.path(file)).value_or(""));
  std::string la, lb;
  int changed = 0;
  while (true) {
    const bool ga = static_cast<bool>(std::getline(a, la)),
               gb = static_cast<bool>(std::getline(b, lb));
    if (ga != gb) return -1;
    if (!ga) return changed;
    if (la != lb) ++changed;
  }
}

TEST(RobotSwap, TheDrawerOpensOnAPandaWithFiveLinesChanged) {
  itasc::testing::ModelCopy panda(itasc::testing::source_path("examples/02_open_drawer"),
                                  "drawer_panda");
  ASSERT_EQ(panda.apply(read_file(itasc::testing::source_path("tests/variants/panda.txt")).value_or("-")),
            "");
  int changed = 0;
  for (const auto& entry : fs::directory_iterator(itasc::testing::source_path("examples/02_open_drawer"))) {
    const int c = changed_lines(entry.path().filename().string(), panda);
    ASSERT_GE(c, 0) << entry.path();
    changed += c;
  }
  EXPECT_LE(changed, 5);

  const fs::path dir = fs::temp_directory_path();
  const std::string stem = "itasc_" + std::to_string(getpid()) + "_panda";
  const std::string log_file = (dir / (stem + ".csv")).string(), out_file = (dir / (stem + ".out")).string();
  const int status = std::system((itasc::testing::itasc_binary() + " run " + panda.path("app.lua") +
                                  " --log " + log_file + " > " + out_file + " 2>&1")
                                     .c_str());
  const std::string out = read_file(out_file).value_or("");
  fs::remove(out_file);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << out;
  std::map<std::string, std::size_t> col;
  std::vector<std::vector<std::string>> rows;
  {
    std::ifstream in(log_file);
    std::string line;
    std::getline(in, line);
    const auto h = split(line);
    for (std::size_t i = 0; i < h.size(); ++i) col[h[i]] = i;
    while (std::getline(in, line)) rows.push_back(split(line));
  }
  fs::remove(log_file);
  ASSERT_GT(rows.size(), 1000u) << out;
  const auto num = [&](std::size_t r, const std::string& c) {
    EXPECT_TRUE(col.count(c)) << "no column " << c;
    return std::strtod(rows[r][col[c]].c_str(), nullptr);
  };
  const auto text = [&](std::size_t r, const std::string& c) -> const std::string& {
    return rows[r][col.at(c)];
  };

  std::size_t grasp = 0, release = 0;
  for (std::size_t i = 0; i < rows.size() && grasp == 0; ++i) {
    if (text(i, "events").find("e_grasp") != std::string::npos) grasp = i;
  }
  ASSERT_GT(grasp, 0u) << "no e_grasp in the log\n" << out;
  EXPECT_LT(num(grasp, "pull_drawer_handle.distance"), 0.002);
  EXPECT_LT(num(grasp, "pull_drawer_handle.angle"), 0.02);
  EXPECT_NE((text(grasp, "events") + text(grasp + 1, "events")).find("e_grasped"), std::string::npos);
  double on_handle = 0.0, opened = 0.0;
  for (std::size_t i = grasp; i < rows.size() && release == 0; ++i) {
    if (text(i, "events").find("e_release") != std::string::npos) {
      release = i;
      break;
    }
    on_handle = std::max(on_handle, num(i, "pull_drawer_handle.distance"));
  }
  ASSERT_GT(release, grasp) << out;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    opened = std::max(opened, num(i, "object[upper_drawer.upper_drawer_joint]"));
  }
  EXPECT_LT(on_handle, 0.005);
  EXPECT_GE(opened, 0.30);

  // The Panda's joints inside robots/panda.urdf's limits at every cycle, never clamped.
  Diagnostics d;
  const auto model = kinematics::load_urdf_file(itasc::testing::source_path("robots/panda.urdf"), d);
  ASSERT_TRUE(model) << itasc::testing::rendered(d);
  const std::vector<std::string> names = model->q_names();
  double margin = INFINITY;
  for (std::size_t j = 0; j < names.size(); ++j) {
    const double lo = model->lower_limits()[static_cast<Eigen::Index>(j)],
                 hi = model->upper_limits()[static_cast<Eigen::Index>(j)];
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const double q = num(i, "q[pr2." + names[j] + "]");
      ASSERT_TRUE(q >= lo && q <= hi) << names[j] << " = " << q << " at row " << i;
      margin = std::min({margin, q - lo, hi - q});
    }
  }
  EXPECT_EQ(num(rows.size() - 1, "clamps"), 0.0);
  EXPECT_EQ(text(rows.size() - 1, "state[application]"), "root.stopped");
  EXPECT_NE(out.find("completed: drawer_opening reached its final state root.stopped"),
            std::string::npos)
      << out;
  std::printf(
      "[ measured ] drawer on a Panda (%d lines changed): reached the handle at t=%.3f s within "
      "%.4f mm and %.5f rad; opened %.4f m, the tool at most %.4f mm off the handle; closest "
      "joint to a limit %.4f; root.stopped at t=%.3f s\n",
      changed, num(grasp, "time"), num(grasp, "pull_drawer_handle.distance") * 1e3,
      num(grasp, "pull_drawer_handle.angle"), opened, on_handle * 1e3, margin,
      num(rows.size() - 1, "time"));
}

}  // namespace
}  // namespace itasc::runtime
