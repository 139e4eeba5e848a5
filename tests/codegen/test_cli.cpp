// `itasc generate` as a user runs it: verification first (a model with errors generates nothing
// and prints the same diagnostics as `itasc check`, exit 1), an existing folder refused unless
// --force, usage errors exit 2.
#include <algorithm>

#include "fixture.hpp"

namespace itasc::codegen::testing {
namespace {

// A copy of the drawer example with `name` misspelled in tasks.lua (the README's example).
fs::path broken_copy(const fs::path& dir) {
  const fs::path app = dir / "open_drawer";
  fs::copy("examples/02_open_drawer", app, fs::copy_options::recursive);
  std::string tasks = slurp(app / "tasks.lua");
  const std::string from = "name = \"pull_drawer_handle\"";
  tasks.replace(tasks.find(from), from.size(), "ame = \"pull_drawer_handle\"");
  write(app / "tasks.lua", tasks);
  return app / "app.lua";
}

TEST(GenerateCli, ModelWithErrorsGeneratesNothingAndPrintsTheDiagnostics) {
  TempDir tmp;
  const fs::path app = broken_copy(tmp.path());
  const std::string tasks = slurp(app.parent_path() / "tasks.lua");
  const int line =
      1 + static_cast<int>(std::count(
              tasks.begin(), tasks.begin() + static_cast<long>(tasks.find("ame =")), '\n'));
  for (std::string_view target : target_names()) {
    SCOPED_TRACE(std::string(target));
    const fs::path out = tmp.path() / ("out_" + std::string(target));
    const CmdRun r = itasc("generate " + app.string() + " --target " + std::string(target) +
                           " -o " + out.string());
    EXPECT_EQ(r.status, 1) << r.out;
    EXPECT_NE(r.out.find((app.parent_path() / "tasks.lua").string() + ":" + std::to_string(line) +
                         ": err@ app.itasc.tasks[1].ame: illegal field 'ame' in sealed dict "
                         "(value: pull_drawer_handle)"),
              std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find("help: did you mean 'name'?"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(app.string() + ": 2 errors; nothing generated"), std::string::npos)
        << r.out;
    EXPECT_FALSE(fs::exists(out));
    // The same diagnostics as `itasc check` (its summary line aside).
    const CmdRun check = itasc("check " + app.string());
    EXPECT_EQ(check.status, 1);
    EXPECT_EQ(r.out.substr(0, r.out.rfind(app.string() + ": 2 errors")),
              check.out.substr(0, check.out.rfind(app.string() + ": 2 errors")));
  }
}

TEST(GenerateCli, ExistingFolderIsRefusedUnlessForced) {
  TempDir tmp;
  const fs::path out = tmp.path() / "out";
  fs::create_directories(out);
  write(out / "keep.txt", "mine");
  CmdRun r = itasc("generate examples/02_open_drawer/app.lua --target dot -o " + out.string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("itasc generate: output folder " + out.string() +
                       " exists; pass --force to write into it"),
            std::string::npos)
      << r.out;
  EXPECT_FALSE(fs::exists(out / "model.dot"));
  r = itasc("generate examples/02_open_drawer/app.lua --target dot -o " + out.string() + " --force");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(fs::exists(out / "model.dot"));
  EXPECT_EQ(slurp(out / "keep.txt"), "mine");
}

TEST(GenerateCli, WritesEveryFileItLists) {
  TempDir tmp;
  const fs::path out = tmp.path() / "out";
  const CmdRun r = itasc("generate examples/02_open_drawer/app.lua --target dot -o " + out.string());
  ASSERT_EQ(r.status, 0) << r.out;
  Diagnostics diags;
  const auto m = load_verified("examples/02_open_drawer/app.lua", diags);
  ASSERT_TRUE(m);
  const auto expected = generate(*m, Target::Dot, {}, diags);
  ASSERT_TRUE(expected);
  for (const File& f : expected->files) {
    EXPECT_NE(r.out.find("  " + f.path + "\n"), std::string::npos) << f.path;
    EXPECT_EQ(slurp(out / f.path), f.text) << f.path;
  }
}

TEST(GenerateCli, UsageErrors) {
  TempDir tmp;
  const std::string o = " -o " + (tmp.path() / "x").string();
  CmdRun r = itasc("generate examples/02_open_drawer/app.lua --target vhdl" + o);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("itasc generate: unknown target 'vhdl' (targets: dot"), std::string::npos)
      << r.out;
  r = itasc("generate examples/02_open_drawer/app.lua" + o);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("needs a model file, --target and -o"), std::string::npos) << r.out;
  r = itasc("generate no/such/app.lua --target dot" + o);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("cannot read model file no/such/app.lua"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(tmp.path() / "x"));
}

}  // namespace
}  // namespace itasc::codegen::testing
