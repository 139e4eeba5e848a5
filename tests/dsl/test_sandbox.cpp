#include <gtest/gtest.h>

#include <lua.hpp>

#include <unistd.h>

#include <ctime>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "itasc/dsl/sandbox.hpp"

namespace itasc::dsl {
namespace {

const std::string kDir = "tests/dsl/sandbox";

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Outcome {
  RunStatus status;
  Diagnostics diags;
  double seconds;
};

Outcome run(const std::string& file, SandboxLimits limits = {}) {
  Sandbox sb(kDir, limits);
  Outcome o{};
  // CPU time of this thread, not wall time: the bound is about the sandbox, not about how busy
  // the machine is.
  const double t0 = thread_cpu_seconds();
  o.status = sb.run_file(kDir + "/" + file, 1, o.diags, "app");
  o.seconds = thread_cpu_seconds() - t0;
  return o;
}

// One diagnostic, and it came quickly: a hostile model never hangs the tool.
void expect_one(const Outcome& o, RunStatus status, const std::string& line) {
  EXPECT_EQ(o.status, status) << run_status_name(o.status);
  ASSERT_EQ(o.diags.size(), 1u);
  EXPECT_EQ(format_line(o.diags.items()[0]), line);
  EXPECT_LT(o.seconds, 1.0);
}

TEST(Sandbox, InfiniteLoopEndsAtTheInstructionLimit) {
  const Outcome o = run("infinite_loop.lua");
  expect_one(o, RunStatus::InstructionLimit,
             "tests/dsl/sandbox/infinite_loop.lua:3: err@ app: instruction limit of 10000000 "
             "exceeded (an endless loop?)");
  EXPECT_NE(o.diags.items()[0].help.find("--max-instructions"), std::string::npos);
}

TEST(Sandbox, PcallCannotSwallowTheInstructionLimit) {
  const Outcome o = run("pcall_loop.lua");
  expect_one(o, RunStatus::InstructionLimit,
             "tests/dsl/sandbox/pcall_loop.lua:2: err@ app: instruction limit of 10000000 "
             "exceeded (an endless loop?)");
}

TEST(Sandbox, InstructionLimitIsConfigurable) {
  SandboxLimits small;
  small.max_instructions = 50'000;
  const Outcome o = run("infinite_loop.lua", small);
  expect_one(o, RunStatus::InstructionLimit,
             "tests/dsl/sandbox/infinite_loop.lua:3: err@ app: instruction limit of 50000 exceeded "
             "(an endless loop?)");
}

TEST(Sandbox, MemoryBombEndsAtTheMemoryLimit) {
  const Outcome o = run("memory_bomb.lua");
  expect_one(o, RunStatus::MemoryLimit,
             "tests/dsl/sandbox/memory_bomb.lua:4: err@ app: memory limit of 64 MiB exceeded");
}

TEST(Sandbox, MemoryLimitIsConfigurable) {
  SandboxLimits small;
  small.max_memory_bytes = 8u << 20;
  const Outcome o = run("memory_bomb.lua", small);
  expect_one(o, RunStatus::MemoryLimit,
             "tests/dsl/sandbox/memory_bomb.lua:4: err@ app: memory limit of 8 MiB exceeded");
}

TEST(Sandbox, OneHugeAllocationNamesTheFileAndLine) {
  expect_one(run("memory_one_huge.lua"), RunStatus::MemoryLimit,
             "tests/dsl/sandbox/memory_one_huge.lua:1: err@ app: memory limit of 64 MiB exceeded");
}

TEST(Sandbox, CpuDeadlineStopsWorkTheInstructionsDoNotSee) {
  // Each turn is a handful of instructions and a megabyte copied: the budget of instructions
  // alone would take hours.
  SandboxLimits l;
  l.max_instructions = 1'000'000'000'000;
  l.max_cpu_seconds = 0.2;
  const Outcome o = run("cpu_burn.lua", l);
  expect_one(o, RunStatus::TimeLimit,
             "tests/dsl/sandbox/cpu_burn.lua:2: err@ app: CPU time limit of 0.2 s exceeded (an "
             "endless loop?)");
  EXPECT_GT(o.seconds, 0.2);
}

TEST(Sandbox, PositionsComeFromTheStackNotFromTheMessage) {
  Sandbox sb(kDir);
  Diagnostics diags;
  lua_State* L = sb.state();
  // A chunk that is no file of the sandbox, raising with a position of its own choosing.
  ASSERT_EQ(luaL_loadstring(L, "error('/etc/passwd:1: x', 0)"), LUA_OK);
  EXPECT_EQ(sb.call_protected(0, 0, "f", diags), RunStatus::RuntimeError);
  ASSERT_EQ(diags.size(), 1u);
  EXPECT_EQ(format_line(diags.items()[0]), "err@ f: /etc/passwd:1: x");
  EXPECT_FALSE(diags.items()[0].where.known());
}

TEST(Sandbox, DeepRecursionIsAStackOverflow) {
  const Outcome o = run("deep_recursion.lua");
  EXPECT_EQ(o.status, RunStatus::RuntimeError);
  ASSERT_EQ(o.diags.size(), 1u);
  EXPECT_EQ(format_line(o.diags.items()[0]),
            "tests/dsl/sandbox/deep_recursion.lua:2: err@ app: stack overflow");
  EXPECT_EQ(o.diags.items()[0].help, "a recursion without end?");
  EXPECT_LT(o.seconds, 1.0);
}

TEST(Sandbox, OsExecuteIsRefusedWithAReason) {
  expect_one(run("os_execute.lua"), RunStatus::RuntimeError,
             "tests/dsl/sandbox/os_execute.lua:3: err@ app: os.execute is not available in a "
             "model: models run in a sandbox without os, io, debug and package");
}

TEST(Sandbox, IoIsRefused) {
  expect_one(run("io_open.lua"), RunStatus::RuntimeError,
             "tests/dsl/sandbox/io_open.lua:1: err@ app: io.open is not available in a model: "
             "models run in a sandbox without os, io, debug and package");
}

TEST(Sandbox, RequireIsRefused) {
  expect_one(run("require.lua"), RunStatus::RuntimeError,
             "tests/dsl/sandbox/require.lua:1: err@ app: require is not available in a model: "
             "models run in a sandbox (use include 'file.lua' to split a model over files)");
}

TEST(Sandbox, BinaryChunksAreRefused) {
  expect_one(run("load_binary.lua"), RunStatus::RuntimeError,
             "tests/dsl/sandbox/load_binary.lua:1: err@ app: binary chunks are not allowed in a "
             "model");
}

TEST(Sandbox, BinaryChunkFileIsRefused) {
  const std::string path = kDir + "/generated_binary.luac";
  {
    std::ofstream out(path, std::ios::binary);
    out << "\x1bLuaT" << std::string(20, '\0');
  }
  const Outcome o = run("generated_binary.luac");
  std::remove(path.c_str());
  EXPECT_EQ(o.status, RunStatus::SyntaxError);
  ASSERT_EQ(o.diags.size(), 1u);
  EXPECT_NE(o.diags.items()[0].message.find("binary chunk"), std::string::npos)
      << o.diags.items()[0].message;
}

TEST(Sandbox, StringDumpIsGone) {
  Sandbox sb(kDir);
  lua_getglobal(sb.state(), "string");
  lua_getfield(sb.state(), -1, "dump");
  EXPECT_TRUE(lua_isnil(sb.state(), -1));
}

TEST(Sandbox, IncludeOutsideTheModelFolderIsRefused) {
  expect_one(run("include_outside.lua"), RunStatus::IncludeOutsideRoot,
             "tests/dsl/sandbox/include_outside.lua:1: err@ app: include of "
             "'../../../../etc/passwd' outside the model's folder is not allowed");
}

TEST(Sandbox, IncludeIsRelativeToTheIncludingFile) {
  Sandbox sb(kDir);
  Diagnostics diags;
  ASSERT_EQ(sb.run_file(kDir + "/include_ok.lua", 1, diags, "app"), RunStatus::Ok);
  EXPECT_TRUE(diags.empty());
  EXPECT_EQ(lua_tointeger(sb.state(), -1), 42);
  EXPECT_EQ(sb.loaded_files(),
            (std::vector<std::string>{kDir + "/include_ok.lua", kDir + "/sub/part.lua",
                                      kDir + "/sub/leaf.lua"}));
}

TEST(Sandbox, IncludeOfAMissingFile) {
  expect_one(run("include_missing.lua"), RunStatus::FileNotFound,
             "tests/dsl/sandbox/include_missing.lua:1: err@ app: cannot include "
             "'tests/dsl/sandbox/missing.lua': no such file");
}

TEST(Sandbox, IncludeCycleEnds) {
  const Outcome o = run("include_self.lua");
  EXPECT_EQ(o.status, RunStatus::RuntimeError);
  ASSERT_EQ(o.diags.size(), 1u);
  EXPECT_EQ(format_line(o.diags.items()[0]),
            "tests/dsl/sandbox/include_self.lua:1: err@ app: includes nested deeper than 32 (does "
            "'include_self.lua' include itself?)");
}

TEST(Sandbox, SyntaxErrorHasFileAndLine) {
  expect_one(run("syntax_error.lua"), RunStatus::SyntaxError,
             "tests/dsl/sandbox/syntax_error.lua:3: err@ app: syntax error: '}' expected (to close "
             "'{' at line 1) near 'uri'");
}

TEST(Sandbox, MissingFile) {
  expect_one(run("no_such_file.lua"), RunStatus::FileNotFound,
             "tests/dsl/sandbox/no_such_file.lua: err@ app: cannot read file "
             "'tests/dsl/sandbox/no_such_file.lua'");
}

TEST(Sandbox, CallProtectedReportsWhereAnActionFailed) {
  Sandbox sb(kDir);
  Diagnostics diags;
  ASSERT_EQ(sb.run_file(kDir + "/action_error.lua", 1, diags, "fsm"), RunStatus::Ok);
  EXPECT_EQ(sb.call_protected(0, 0, "root.reach.entry", diags), RunStatus::RuntimeError);
  ASSERT_EQ(diags.size(), 1u);
  EXPECT_EQ(format_line(diags.items()[0]),
            "tests/dsl/sandbox/action_error.lua:2: err@ root.reach.entry: bad value 3");
  EXPECT_EQ(lua_gettop(sb.state()), 0);
}

TEST(Sandbox, EveryCallGetsAFreshBudget) {
  Sandbox sb(kDir, SandboxLimits{200'000, 64u << 20, 32});
  Diagnostics diags;
  // Each call runs ~100k instructions: under the budget one at a time, over it together.
  luaL_loadstring(sb.state(), "return function() local s = 0 for i = 1, 30000 do s = s + i end return s end");
  ASSERT_EQ(lua_pcall(sb.state(), 0, 1, 0), LUA_OK);
  for (int i = 0; i < 5; ++i) {
    lua_pushvalue(sb.state(), -1);
    ASSERT_EQ(sb.call_protected(0, 1, "f", diags), RunStatus::Ok) << i;
    lua_pop(sb.state(), 1);
  }
  EXPECT_TRUE(diags.empty());
}

}  // namespace
}  // namespace itasc::dsl

namespace itasc::dsl {
namespace {

// A model folder far longer than LUA_IDSIZE (60): Lua would cut "@<path>" chunk names to
// "...<end of path>" in every message; the sandbox's chunk aliases keep the whole path.
struct LongFolder {
  LongFolder() {
    dir = std::filesystem::temp_directory_path() /
          ("itasc_" + std::to_string(getpid()) + "_a_deliberately_long_folder_name_for_models") /
          "another_level_of_folders_that_makes_the_path_long" / "model";
    std::filesystem::create_directories(dir / "parts");
  }
  ~LongFolder() { std::filesystem::remove_all(dir.parent_path().parent_path()); }
  std::string write(const std::string& name, const std::string& text) const {
    const std::string p = (dir / name).string();
    std::ofstream(p) << text;
    return p;
  }
  std::filesystem::path dir;
};

Outcome run_in(const LongFolder& f, const std::string& file, SandboxLimits limits = {}) {
  Sandbox sb(f.dir.string(), limits);
  Outcome o{};
  const double t0 = thread_cpu_seconds();
  o.status = sb.run_file(file, 1, o.diags, "app");
  o.seconds = thread_cpu_seconds() - t0;
  return o;
}

TEST(SandboxLongPath, RuntimeErrorKeepsTheWholePathAndLine) {
  LongFolder f;
  const std::string app = f.write("app.lua", "-- a model\nlocal n = #my_robots\nreturn n\n");
  ASSERT_GT(app.size(), 100u);
  expect_one(run_in(f, app), RunStatus::RuntimeError,
             app + ":2: err@ app: attempt to get length of a nil value (global 'my_robots')");
}

TEST(SandboxLongPath, ErrorInAnIncludedFileAndIncludesRelativeToIt) {
  LongFolder f;
  // parts/a.lua includes b.lua next to itself (caller_dir must see the real folder), which fails.
  f.write("parts/b.lua", "local t = {}\n\nreturn t.x.y\n");
  f.write("parts/a.lua", "return include 'b.lua'\n");
  const std::string app = f.write("app.lua", "return include 'parts/a.lua'\n");
  const std::string b = (f.dir / "parts" / "b.lua").string();
  expect_one(run_in(f, app), RunStatus::RuntimeError,
             b + ":3: err@ app: attempt to index a nil value (field 'x')");
}

TEST(SandboxLongPath, ErrorRaisedFromCAndSyntaxError) {
  LongFolder f;
  const std::string os = f.write("os.lua", "\nos.execute('ls')\n");
  expect_one(run_in(f, os), RunStatus::RuntimeError,
             os + ":2: err@ app: os.execute is not available in a model: models run in a sandbox "
                  "without os, io, debug and package");
  const std::string syntax = f.write("syntax.lua", "return {\n  a = 1\n  b = 2 }\n");
  expect_one(run_in(f, syntax), RunStatus::SyntaxError,
             syntax + ":3: err@ app: syntax error: '}' expected (to close '{' at line 1) near 'b'");
}

TEST(SandboxLongPath, LimitsNameTheWholePath) {
  LongFolder f;
  const std::string loop = f.write("loop.lua", "local i = 0\nwhile true do i = i + 1 end\n");
  SandboxLimits small;
  small.max_instructions = 100'000;
  expect_one(run_in(f, loop, small), RunStatus::InstructionLimit,
             loop + ":2: err@ app: instruction limit of 100000 exceeded (an endless loop?)");
  const std::string bomb = f.write(
      "bomb.lua", "local t = {}\nfor i = 1, 1e9 do\n  t[i] = string.rep('x', 4096) .. i\nend\n");
  SandboxLimits tight;
  tight.max_memory_bytes = 8u << 20;
  expect_one(run_in(f, bomb, tight), RunStatus::MemoryLimit,
             bomb + ":3: err@ app: memory limit of 8 MiB exceeded");
}

TEST(SandboxLongPath, ActionsCalledLaterAndTracebacks) {
  LongFolder f;
  const std::string fsm =
      f.write("fsm.lua", "return function()\n  error('bad value ' .. 3)\nend\n");
  Sandbox sb(f.dir.string());
  Diagnostics diags;
  ASSERT_EQ(sb.run_file(fsm, 1, diags, "fsm"), RunStatus::Ok);
  lua_State* L = sb.state();
  // What Lua's own debug functions see, mapped back to the file.
  lua_Debug ar;
  lua_pushvalue(L, -1);
  ASSERT_NE(lua_getinfo(L, ">S", &ar), 0);
  EXPECT_EQ(chunk_file(L, ar.source), fsm);
  EXPECT_EQ(chunk_file(L, "=(load)"), "");
  const std::string alias = ar.source + 1;  // "@1": what Lua writes in positions
  EXPECT_EQ(sb.call_protected(0, 0, "root.reach.entry", diags), RunStatus::RuntimeError);
  ASSERT_EQ(diags.size(), 1u);
  EXPECT_EQ(format_line(diags.items()[0]), fsm + ":2: err@ root.reach.entry: bad value 3");
  // A traceback names every frame by its file.
  const std::string tb = alias + ":2: in function <" + alias + ":1>\n\t(...tail calls...)";
  EXPECT_EQ(map_chunk_names(L, tb), fsm + ":2: in function <" + fsm + ":1>\n\t(...tail calls...)");
  EXPECT_EQ(map_chunk_names(L, "mail me@1: or @99:"), "mail me@1: or @99:");
  // A chunk loaded by the model cannot pose as one of its files.
  ASSERT_EQ(luaL_loadstring(L, "return load('error(1)', '=@1')"), LUA_OK);
  ASSERT_EQ(lua_pcall(L, 0, 1, 0), LUA_OK);
  ASSERT_EQ(lua_getinfo(L, ">S", &ar), 1);
  EXPECT_EQ(chunk_file(L, ar.source), "");
}

}  // namespace
}  // namespace itasc::dsl
