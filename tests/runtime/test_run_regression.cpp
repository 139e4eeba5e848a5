// `itasc run` of the drawer reproduces the trajectory recorded before the engine became a library
// (issue 11): the caller-owned loop, the driver interface and the split of the engine must not
// change a single joint position beyond rounding. The reference (tests/runtime/data/
// open_drawer_q.csv, recorded from examples/open_drawer, now examples/02_open_drawer; re-recorded
// once, on purpose, when the cylindrical VKC began holding its angle near the axis, issue 21)
// holds every 25th row of the log and the last one, printed with 17 digits.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "itasc/core/source.hpp"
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

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int col(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return static_cast<int>(i);
    }
    return -1;
  }
};

Table read_csv(const std::string& path) {
  Table t;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (t.header.empty()) {
      t.header = split(line);
    } else {
      t.rows.push_back(split(line));
    }
  }
  return t;
}

TEST(RunRegression, DrawerTrajectoryEqualsTheOneRecordedBeforeTheRefactor) {
  const std::string tag = "itasc_" + std::to_string(getpid()) + "_regression";
  const std::string log = (fs::temp_directory_path() / (tag + ".csv")).string();
  const std::string out = (fs::temp_directory_path() / (tag + ".out")).string();
  const std::string cmd = itasc::testing::itasc_binary() + " run " +
                          itasc::testing::source_path("examples/02_open_drawer/app.lua") +
                          " --quiet --log " + log + " > " + out + " 2>&1";
  const int status = std::system(cmd.c_str());
  const std::string output = read_file(out).value_or("");
  ASSERT_TRUE(WIFEXITED(status)) << output;
  ASSERT_EQ(WEXITSTATUS(status), 0) << output;
  EXPECT_NE(output.find("completed: drawer_opening reached its final state root.stopped at t = "
                        "12.184 s (12184 cycles"),
            std::string::npos)
      << output;

  const Table ref = read_csv(itasc::testing::source_path("tests/runtime/data/open_drawer_q.csv"));
  const Table got = read_csv(log);
  fs::remove(log);
  fs::remove(out);
  ASSERT_GT(ref.rows.size(), 400u);
  ASSERT_EQ(got.rows.size(), 12185u);  // the state after start, then one row per cycle
  // The last reference row is the last row of the run.
  ASSERT_EQ(std::stoul(ref.rows.back()[0]), got.rows.size() - 1);

  double worst = 0.0;
  std::string worst_at;
  for (std::size_t c = 1; c < ref.header.size(); ++c) {
    const int gc = got.col(ref.header[c]);
    ASSERT_GE(gc, 0) << "no column " << ref.header[c] << " in the log";
    for (const auto& r : ref.rows) {
      const std::size_t row = std::stoul(r[0]);
      const double want = std::strtod(r[c].c_str(), nullptr);
      const double have = std::strtod(got.rows[row][gc].c_str(), nullptr);
      const double d = std::abs(have - want);
      if (!(d <= worst)) {
        worst = d;
        worst_at = ref.header[c] + " at row " + r[0];
      }
    }
  }
  EXPECT_LE(worst, 1e-12) << "largest difference " << worst << ": " << worst_at;
}

}  // namespace
}  // namespace itasc::runtime
