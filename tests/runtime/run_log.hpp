// `itasc run APP --log FILE.csv` from a test, and the CSV log it writes, read by column name
// (the compliance and comanipulation tests judge whole runs from it, as a user would).
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "itasc/core/source.hpp"
#include "support.hpp"

namespace itasc::testing {

struct RunLog {
  std::map<std::string, std::size_t> column;
  std::vector<std::vector<std::string>> rows;

  bool has(const std::string& name) const { return column.count(name) != 0; }
  std::size_t col(const std::string& name) const {
    const auto it = column.find(name);
    if (it == column.end()) {
      ADD_FAILURE() << "no column " << name;
      return 0;
    }
    return it->second;
  }
  double num(std::size_t row, const std::string& name) const {
    return std::strtod(rows[row][col(name)].c_str(), nullptr);
  }
  const std::string& text(std::size_t row, const std::string& name) const {
    return rows[row][col(name)];
  }
  // The first row at or after `from` whose events hold `event` (rows.size() when none).
  std::size_t find_event(const std::string& event, std::size_t from = 0) const {
    for (std::size_t i = from; i < rows.size(); ++i) {
      std::istringstream words(text(i, "events"));
      std::string w;
      while (words >> w) {
        if (w == event) return i;
      }
    }
    return rows.size();
  }
};

inline std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

struct RunResult {
  int exit_code = -1;
  std::string output;
  RunLog log;
};

// Runs `itasc run app --log <tmp>.csv` and reads the log back.
inline RunResult itasc_run(const std::string& app, const std::string& tag,
                           const std::string& options = "") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path();
  const std::string base = "itasc_" + std::to_string(getpid()) + "_" + tag;
  const std::string log = (dir / (base + ".csv")).string();
  const std::string out = (dir / (base + ".out")).string();
  const std::string cmd =
      itasc_binary() + " run " + app + " --log " + log + " " + options + " > " + out + " 2>&1";
  RunResult r;
  const int status = std::system(cmd.c_str());
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.output = read_file(out).value_or("");
  std::ifstream in(log);
  std::string line;
  if (std::getline(in, line)) {
    const std::vector<std::string> header = split_csv(line);
    for (std::size_t i = 0; i < header.size(); ++i) r.log.column[header[i]] = i;
    while (std::getline(in, line)) r.log.rows.push_back(split_csv(line));
  }
  fs::remove(log);
  fs::remove(out);
  return r;
}

}  // namespace itasc::testing
