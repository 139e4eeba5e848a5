// Paths for the tests, and edited copies of shipped models.
//
// Every test process starts in the source tree (see model_copy.cpp), so a model path in a test
// and in a golden diagnostic reads as a user who runs `itasc` from the repository root sees it,
// whichever directory ctest or a developer starts the test from.
//
//   itasc::testing::ModelCopy left("examples/02_open_drawer", "left");
//   left.replace("itasc.lua", "pr2.r_gripper_tool_frame", "pr2.l_gripper_tool_frame");
//   run(left.path("app.lua"));
#pragma once

#include <filesystem>
#include <string>

#include "itasc/core/diagnostic.hpp"

namespace itasc::testing {

// Diagnostics as `itasc check` prints them, for a failing assertion's message:
//   ASSERT_TRUE(model) << rendered(diags);
std::string rendered(const Diagnostics& diags);

// The repository the tests were built from (absolute).
const std::string& source_dir();
// `relative` inside the repository, absolute.
std::string source_path(const std::string& relative);
// The `itasc` executable under test: $ITASC_BINARY, else the one built with the tests.
const std::string& itasc_binary();

// A copy of a model folder in a fresh temporary folder, removed again with the object. The copy
// is at root()/subdir, so a test can reproduce a relative layout such as tests/corpus/<case>.
class ModelCopy {
 public:
  ModelCopy(const std::string& from, const std::string& tag, const std::string& subdir = "");
  ~ModelCopy();
  ModelCopy(const ModelCopy&) = delete;
  ModelCopy& operator=(const ModelCopy&) = delete;

  const std::filesystem::path& root() const { return root_; }
  const std::filesystem::path& dir() const { return dir_; }
  std::string path(const std::string& file) const { return (dir_ / file).string(); }

  // Replaces every `from` in `file` by `to`; returns how many (0: nothing matched, the test's
  // base has changed under it).
  int replace(const std::string& file, const std::string& from, const std::string& to);
  // Renames a file of the copy; false when it does not exist.
  bool rename(const std::string& from, const std::string& to);
  // Applies a recipe (tests/corpus/<case>/derive.txt): one edit per line,
  //   <file> | <text> | <replacement>     every <text> in <file> becomes <replacement>
  //                                       (`\n` in either: a line break)
  //   rename <file> <new name>
  // blank lines and lines starting with '#' ignored. Returns "" or what failed.
  std::string apply(const std::string& recipe);

 private:
  std::filesystem::path root_, dir_;
};

}  // namespace itasc::testing
