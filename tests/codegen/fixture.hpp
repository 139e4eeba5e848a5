// Shared by the code generation tests: the model loaded and verified as `itasc generate` does,
// subprocesses (the itasc binary, graphviz, cmake), temporary folders.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "itasc/codegen/generate.hpp"
#include "itasc/load.hpp"
#include "itasc/model/model.hpp"
#include "itasc/runtime/engine.hpp"

namespace itasc::codegen::testing {

namespace fs = std::filesystem;

struct CmdRun {
  int status = -1;
  std::string out;  // stdout and stderr
};

// Runs a shell command line, stdout and stderr together.
inline CmdRun shell(const std::string& cmd) {
  CmdRun r;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf;
  std::size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

inline std::string itasc_binary() {
  const char* bin = std::getenv("ITASC_BINARY");
  EXPECT_NE(bin, nullptr) << "ITASC_BINARY is set by ctest";
  return bin ? bin : "itasc";
}

inline CmdRun itasc(const std::string& args) { return shell(itasc_binary() + " " + args); }

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

// A fresh folder under the system's temporary directory, removed with the object.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = fs::temp_directory_path() /
            ("itasc_codegen_" + std::to_string(rd()) + "_" + std::to_string(::getpid()));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// A CSV log (`itasc run --log`, the generated programs' --log) as text cells.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int column(const std::string& name) const {  // -1 when absent
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return static_cast<int>(i);
    }
    return -1;
  }
  std::size_t col(const std::string& name) const {  // a test failure when absent
    const int c = column(name);
    if (c < 0) ADD_FAILURE() << "no column " << name;
    return c < 0 ? 0 : static_cast<std::size_t>(c);
  }
  double num(std::size_t row, std::size_t col) const { return std::stod(rows[row][col]); }
};

inline Csv read_csv(const fs::path& p) {
  Csv c;
  std::istringstream in(slurp(p));
  auto split = [](const std::string& l) {
    std::vector<std::string> v;
    std::string cell;
    std::istringstream s(l);
    while (std::getline(s, cell, ',')) v.push_back(cell);
    return v;
  };
  std::string line;
  if (std::getline(in, line)) c.header = split(line);
  while (std::getline(in, line)) c.rows.push_back(split(line));
  return c;
}

// The package installed by tests/package's fixture (ctest sets ITASC_TEST_PREFIX).
inline std::string prefix() {
  const char* p = std::getenv("ITASC_TEST_PREFIX");
  EXPECT_NE(p, nullptr) << "ITASC_TEST_PREFIX: the installed package (ctest sets it)";
  return p ? p : "";
}

// The model as `itasc generate` verifies it (every check of `itasc check`).
inline std::optional<model::Model> load_verified(const std::string& file, Diagnostics& diags) {
  return itasc::load(file, {}, diags);
}

inline std::string render(const Diagnostics& d) {
  std::ostringstream o;
  render_text(o, d);
  return o.str();
}

}  // namespace itasc::codegen::testing
