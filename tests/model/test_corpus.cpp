// The corpus of invalid (and a few valid) models: each tests/corpus/<case>/app.lua is checked by
// the real `itasc check`, and its output must be exactly tests/corpus/<case>/expected.txt (and
// expected.json where present). A case with a derive.txt instead of an app.lua is one edit of a
// base case: tests/corpus/paper_listings (the paper's listings), or the case a `base <case>` line
// of the recipe names (tests/corpus/robust_base for the robust_* cases). The test copies the
// base to <tmp>/tests/corpus/<case>, adds the case's own files (a URDF it needs), applies the
// recipe, and checks it from <tmp>, so the diagnostics name the same relative files as the
// golden. ITASC_UPDATE_GOLDEN=1 rewrites the goldens instead: review every
// line of the diff before committing them.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "itasc/core/source.hpp"
#include "support.hpp"

namespace {

namespace fs = std::filesystem;

struct ItascRun {
  std::string out;
  int status = -1;
  double cpu_seconds = 0;  // of the child: a busy machine stretches wall time, not this
};

#ifdef __SANITIZE_ADDRESS__
constexpr double kCpuSecondsPerCase = 4.0;
#else
constexpr double kCpuSecondsPerCase = 1.0;
#endif

double children_cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_CHILDREN, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// `itasc <args>` run in `cwd` (the source tree unless given).
ItascRun run_itasc(const std::string& args, const std::string& cwd = "") {
  const std::string& bin = itasc::testing::itasc_binary();
  ItascRun r;
  const double t0 = children_cpu_seconds();
  const std::string cd = cwd.empty() ? "" : "cd '" + cwd + "' && ";
  FILE* p = popen((cd + bin + " " + args + " 2>/dev/null").c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  std::size_t n = 0;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = pclose(p);
  r.cpu_seconds = children_cpu_seconds() - t0;
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

// The cases with `with_file`; for "app.lua", the derived ones (derive.txt) too.
std::vector<std::string> cases(const char* with_file = "app.lua") {
  std::vector<std::string> out;
  const fs::path dir = itasc::testing::source_path("tests/corpus");
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const bool derived = std::string(with_file) == "app.lua" && fs::exists(e.path() / "derive.txt");
    if (e.is_directory() && (fs::exists(e.path() / with_file) || derived)) {
      out.push_back(e.path().filename().string());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

bool update_goldens() {
  const char* u = std::getenv("ITASC_UPDATE_GOLDEN");
  return u != nullptr && std::string(u) == "1";
}

// The case a recipe derives from (its `base <case>` line; the paper's listings when it has none),
// and the recipe without that line.
std::pair<std::string, std::string> split_base(const std::string& recipe) {
  std::string base = "paper_listings", rest;
  std::istringstream in(recipe);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("base ", 0) == 0) {
      base = line.substr(5);
      while (!base.empty() && (base.back() == ' ' || base.back() == '\r')) base.pop_back();
      rest += "\n";  // keeps the recipe's line numbers for its diagnostics
    } else {
      rest += line + "\n";
    }
  }
  return {base, rest};
}

class Corpus : public ::testing::TestWithParam<std::string> {
 protected:
  // Where the case's model is checked from: the source tree, or a temporary copy of the base
  // with the case's recipe applied.
  void SetUp() override {
    const std::string dir = "tests/corpus/" + GetParam();
    const std::string recipe = dir + "/derive.txt";
    if (!fs::exists(recipe)) return;
    const auto [base, edits] = split_base(itasc::read_file(recipe).value_or(""));
    ASSERT_TRUE(fs::exists("tests/corpus/" + base + "/app.lua")) << recipe << ": no base " << base;
    copy_ = std::make_unique<itasc::testing::ModelCopy>("tests/corpus/" + base, GetParam(), dir);
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string name = e.path().filename().string();
      if (name == "derive.txt" || name.rfind("expected.", 0) == 0) continue;
      fs::copy(e.path(), copy_->dir() / name,
               fs::copy_options::recursive | fs::copy_options::overwrite_existing);
    }
    const std::string failed = copy_->apply(edits);
    ASSERT_EQ(failed, "") << recipe;
    cwd_ = copy_->root().string();
  }

  void compare(const std::string& golden, const std::string& args) {
    const ItascRun r = run_itasc(args, cwd_);
    if (update_goldens()) {
      std::ofstream(golden, std::ios::binary) << r.out;
      return;
    }
    const auto expected = itasc::read_file(golden);
    ASSERT_TRUE(expected.has_value()) << "no golden " << golden;
    EXPECT_EQ(r.out, *expected) << "itasc " << args;
    // Exit status 1 exactly when the golden reports an error.
    const bool errors = expected->find("err@") != std::string::npos ||
                        expected->find("\"severity\":\"err\"") != std::string::npos;
    EXPECT_EQ(r.status, errors ? 1 : 0) << "itasc " << args;
    // Hostile models included: every case ends within a second of computing (the sanitizer
    // flavour runs the same work 3-5x slower: 0.8 s for the largest hostile model here).
    EXPECT_LT(r.cpu_seconds, kCpuSecondsPerCase) << "itasc " << args;
  }

  std::unique_ptr<itasc::testing::ModelCopy> copy_;
  std::string cwd_;
};

TEST_P(Corpus, TextOutputMatchesGolden) {
  const std::string dir = "tests/corpus/" + GetParam();
  compare(dir + "/expected.txt", "check " + dir + "/app.lua");
}

class CorpusJson : public Corpus {};

TEST_P(CorpusJson, JsonOutputMatchesGolden) {
  const std::string dir = "tests/corpus/" + GetParam();
  compare(dir + "/expected.json", "check --format json " + dir + "/app.lua");
}

const auto kName = [](const ::testing::TestParamInfo<std::string>& i) { return i.param; };
INSTANTIATE_TEST_SUITE_P(Cases, Corpus, ::testing::ValuesIn(cases()), kName);
INSTANTIATE_TEST_SUITE_P(Cases, CorpusJson, ::testing::ValuesIn(cases("expected.json")), kName);

TEST(CorpusCoverage, EveryMessageOfThePapersSectionSixIsReproducedVerbatim) {
  // The paper's messages (section VI), each with the path it prints.
  const std::vector<std::pair<std::string, std::string>> paper = {
      {"paper_misspelled_field",
       "err@ app.itasc.tasks[1].ame: illegal field 'ame' in sealed dict (value: pull_drawer_handle)"},
      {"paper_misspelled_field", "err@ app.itasc.tasks[1]: non-optional field 'name' missing"},
      {"paper_wrong_type", "err@ app.itasc.tasks[2].name: not a string but a number"},
      {"paper_unresolved_robot", "err@ app: failed to resolve SceneElement.robot: PR3"},
      {"paper_missing_file",
       "err@ app.itasc.tasks[1].fsm.fsm: non-existing configuration file pr2robot.cpf"},
      {"paper_identical_chain_segments",
       "err@ app.itasc.tasks[1].vkc.config[2].chain: identical consecutive chain segments (1-2)"},
      {"paper_duplicate_name", "err@ : duplicate use of name pr2"},
      {"paper_outdated_version",
       "warn@ app.itasc.dsl_version: Current iTaSC meta-model version number 0.1, does not match "
       "required version number 0.2"},
  };
  for (const auto& [c, message] : paper) {
    const auto golden = itasc::read_file("tests/corpus/" + c + "/expected.txt");
    ASSERT_TRUE(golden.has_value()) << c;
    EXPECT_NE(golden->find(": " + message + "\n"), std::string::npos) << c << ": " << message;
  }
}

TEST(CheckCommand, UsageErrorsAndUnreadableFilesExitWithTwo) {
  EXPECT_EQ(run_itasc("check").status, 2);
  EXPECT_EQ(run_itasc("check examples/02_open_drawer/app.lua --format yaml").status, 2);
  EXPECT_EQ(run_itasc("check examples/02_open_drawer/app.lua --max-memory lots").status, 2);
  EXPECT_EQ(run_itasc("check examples/02_open_drawer/app.lua --bogus").status, 2);
  const ItascRun missing = run_itasc("check tests/corpus/no_such_case/app.lua");
  EXPECT_EQ(missing.status, 2);
  EXPECT_EQ(missing.out,
            "err@ : cannot read model file tests/corpus/no_such_case/app.lua\n"
            "tests/corpus/no_such_case/app.lua: 1 error, 0 warnings\n");
}

TEST(CheckCommand, TheShippedExampleHasNoDiagnostic) {
  const ItascRun r = run_itasc("check examples/02_open_drawer/app.lua");
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.out, "examples/02_open_drawer/app.lua: 0 errors, 0 warnings\n");
  const ItascRun j = run_itasc("check --format json examples/02_open_drawer/app.lua");
  EXPECT_EQ(j.status, 0);
  EXPECT_EQ(j.out, "{\"diagnostics\":[],\"errors\":0,\"warnings\":0}\n");
}

TEST(CheckCommand, LimitsAreConfigurable) {
  EXPECT_EQ(run_itasc("check examples/02_open_drawer/app.lua --max-instructions 100000").status, 0);
  const ItascRun tight = run_itasc("check tests/corpus/sandbox_infinite_loop/app.lua --max-instructions 5000");
  EXPECT_EQ(tight.status, 1);
  EXPECT_NE(tight.out.find("instruction limit of 5000 exceeded"), std::string::npos) << tight.out;
  const ItascRun bomb = run_itasc("check tests/corpus/sandbox_memory_bomb/app.lua --max-memory 4");
  EXPECT_EQ(bomb.status, 1);
  EXPECT_NE(bomb.out.find("memory limit of 4 MiB exceeded"), std::string::npos) << bomb.out;
}

}  // namespace
