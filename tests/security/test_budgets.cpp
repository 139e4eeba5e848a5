// Class "budgets bypassed: hangs" (issue 20): whatever a model does, `itasc check` ends quickly
// with one diagnostic at the model's line: loops in finalizers, in xpcall handlers, in __close and
// __tostring, work done in C by the string and table libraries, limits swallowed by pcall or
// coroutine.resume, and files that would block or never end (FIFOs, devices, huge files).
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <string>

#include "hostile.hpp"
#include "support.hpp"

namespace itasc::security {
namespace {

namespace fs = std::filesystem;

// A folder for one hostile model; everything a test runs must end well inside kDeadline.
class Budgets : public ::testing::Test {
 protected:
  static constexpr double kDeadline = 60;  // seconds of wall time before the test kills itasc
  // CPU seconds of itasc: "ends quickly", whatever the load of the machine (the sandbox's own
  // deadline is 2 s; a sanitizer build is slower).
  static constexpr double kQuick = 4;

  Budgets() {
    dir_ = fs::temp_directory_path() /
           ("itasc_sec_budget_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  ~Budgets() override { fs::remove_all(dir_); }

  std::string app() const { return (dir_ / "app.lua").string(); }

  // Runs `itasc check` on a model of these lines; expects exit 1 and the first output line.
  Outcome check(const std::string& source, const std::string& first_line,
                const std::vector<std::string>& extra = {}) {
    write_file(dir_ / "app.lua", source);
    std::vector<std::string> args{"check", app()};
    args.insert(args.end(), extra.begin(), extra.end());
    const Outcome r = itasc(args, kDeadline);
    EXPECT_FALSE(r.timed_out) << source;
    EXPECT_LT(r.cpu_seconds, kQuick) << source;
    EXPECT_EQ(r.status, 1) << r.all();
    EXPECT_EQ(line(r.out, 0), first_line) << r.out;
    return r;
  }
  std::string at(int n) const { return app() + ":" + std::to_string(n) + ": err@ app: "; }
  std::string instructions(int n) const {
    return at(n) + "instruction limit of 10000000 exceeded (an endless loop?)";
  }
  std::string memory(int n) const { return at(n) + "memory limit of 16 MiB exceeded"; }

  fs::path dir_;
};

TEST_F(Budgets, FinalizersAreRefused) {
  check("local t = {}\nsetmetatable(t, {__gc = function() while true do end end})\n",
        at(2) +
            "finalizers (__gc) are not available in a model: they would run outside the "
            "sandbox's limits");
  // Not even a __gc that is no function (Lua would still mark the table), nor one set later on
  // a metatable the host made.
  check("setmetatable({}, {__gc = true})\n",
        at(1) +
            "finalizers (__gc) are not available in a model: they would run outside the "
            "sandbox's limits");
  check("local mt = getmetatable('')\nmt.__gc = function() while true do end end\n",
        at(2) + "attempt to index a nil value (local 'mt')");
}

TEST_F(Budgets, AnXpcallHandlerThatLoopsIsStopped) {
  check("xpcall(function() error('x') end,\n  function(m) while true do end end)\n",
        instructions(2));
  // A handler that raises again and again.
  check("local function h(m) error(m) end\nxpcall(error, h)\nreturn 1\n",
        app() + ": err@ app: the model file returns a number, not an Application");
}

TEST_F(Budgets, LoopsInCloseAndTostringAreStopped) {
  check(
      "do\n  local x <close> = setmetatable({}, {__close = function() while true do end "
      "end})\nend\n",
      instructions(2));
  check(
      "local t = setmetatable({}, {__tostring = function() while true do end end})\n"
      "return string.format('%s', t)\n",
      instructions(1));
}

TEST_F(Budgets, PcallAndCoroutinesCannotSwallowALimit) {
  check("while true do\n  pcall(string.rep, 'x', 1e12)\nend\n", memory(2));
  check(
      "while true do\n  coroutine.resume(coroutine.create(function() while true do end "
      "end))\nend\n",
      instructions(2));
  check("while true do\n  pcall(function() while true do end end)\nend\n", instructions(2));
}

TEST_F(Budgets, StringRepOfNothingOrOfTooMuch) {
  // string.rep("", 1e18) makes nothing, a billion billion times, in C.
  check("local s = string.rep('', 1e18)\nlocal t = string.rep('', 1e18, '')\nreturn s .. t\n",
        app() + ": err@ app: the model file returns a string, not an Application");
  check("\nlocal s = string.rep('ab', 1e15, ',')\n", memory(2));
}

TEST_F(Budgets, StringWorkInCIsCharged) {
  check("local s = string.rep('x', 1e6)\nfor i = 1, 1e9 do local t = s:rep(2) end\n",
        instructions(2));
  check("local s = string.rep('x', 1e6)\nfor i = 1, 1e9 do s:gsub('y', 'z') end\n",
        instructions(2));
  check("local s = string.rep('x', 1e6)\nfor i = 1, 1e9 do local u = s:upper() end\n",
        instructions(2));
  check("local s = string.rep('x', 1e6)\nfor i = 1, 1e9 do local n = utf8.len(s) end\n",
        instructions(2));
}

TEST_F(Budgets, BacktrackingPatternsAreRefused) {
  check("local s = ('a'):rep(5000)\nreturn s:find('a*a*a*b')\n",
        at(2) +
            "string.find: pattern 'a*a*a*b' on a string of 5000 bytes could take 6.26e+14 "
            "steps to match (a model may take at most 1e+08): use fewer repetitions (*, +, -) "
            "or a shorter string");
  check("local s = ('a'):rep(1e6)\nreturn s:match('.-b')\n",
        at(2) +
            "string.match: pattern '.-b' on a string of 1000000 bytes could take 1e+12 steps "
            "to match (a model may take at most 1e+08): use fewer repetitions (*, +, -) or a "
            "shorter string");
  check("local s = ('(('):rep(1e5)\nfor k in s:gmatch('%b()') do end\n",
        at(2) +
            "string.gmatch: pattern '%b()' on a string of 200000 bytes could take 4e+10 steps "
            "to match (a model may take at most 1e+08): use fewer repetitions (*, +, -) or a "
            "shorter string");
  // Plain text and short strings stay as they are.
  check(
      "local s = ('a'):rep(1e6)\nlocal i = s:find('a*b', 1, true)\nlocal j = ('  x  "
      "'):match('^%s*(.-)%s*$')\n"
      "return i == nil and j == 'x' and Application or nil\n",
      app() + ": err@ app: the model file returns a function, not an Application");
}

TEST_F(Budgets, TableWorkInCIsCharged) {
  check("local t = table.move({}, 1, math.maxinteger - 1, 1, {})\n", instructions(1));
  check("local t = {}\nfor i = 1, 1e7 do table.insert(t, 1, i) end\n", instructions(2));
  check(
      "local t = {}\nfor i = 1, 1e5 do t[i] = i end\nfor i = 1, 1e9 do local s = table.concat(t, "
      "',') end\n",
      at(3) + "instruction limit of 10000000 exceeded (an endless loop?)");
}

TEST_F(Budgets, MemoryGrowthEndsAtItsLine) {
  check("local s = 'x'\nwhile true do\n  s = s .. s\nend\n", memory(3));
  check("local t = {}\nfor i = 1, 1e9 do\n  t[i] = {i}\nend\n", memory(3));
}

TEST_F(Budgets, ModelFilesThatWouldBlockOrNeverEnd) {
  // As the model itself: exit 2, as for any unreadable model file.
  ASSERT_EQ(mkfifo((dir_ / "fifo.lua").c_str(), 0600), 0);
  for (const std::string& f : {(dir_ / "fifo.lua").string(), std::string("/dev/zero"),
                               std::string("/proc/self/status"), dir_.string()}) {
    const Outcome r = itasc({"check", f}, kDeadline);
    EXPECT_FALSE(r.timed_out) << f;
    EXPECT_EQ(r.status, 2) << f << ": " << r.all();
    EXPECT_EQ(line(r.out, 0), "err@ : cannot read model file " + f) << r.out;
  }
  // As includes: a FIFO, a device, an endless file of the system, a file beyond 16 MiB.
  fs::create_symlink("/dev/zero", dir_ / "zero.lua");
  fs::create_symlink("/proc/self/environ", dir_ / "environ.lua");
  write_file(dir_ / "big.lua", "");
  fs::resize_file(dir_ / "big.lua", (std::uintmax_t{16} << 20) + 1);
  check("include 'fifo.lua'\n",
        at(1) + "cannot include: '" + (dir_ / "fifo.lua").string() + "' is a FIFO, not a file");
  check("include 'zero.lua'\n",
        at(1) + "include of 'zero.lua' outside the model's folder is not allowed");
  check("include 'environ.lua'\n",
        at(1) + "include of 'environ.lua' outside the model's folder is not allowed");
  check("include 'big.lua'\n",
        at(1) + "cannot include: file '" + (dir_ / "big.lua").string() + "' is larger than 16 MiB");
  check("include '.'\n", at(1) + "cannot include: '" + dir_.string() + "' is a folder, not a file");
}

TEST_F(Budgets, ReferencedFilesThatWouldBlock) {
  testing::ModelCopy copy("examples/02_open_drawer", "sec_budget_fifo", "model");
  ASSERT_EQ(mkfifo((copy.dir() / "pipe.cpf").c_str(), 0600), 0);
  ASSERT_EQ(copy.replace("app.lua", "\"file://approach_traj_gen.cpf\"", "\"file://pipe.cpf\""), 1);
  ASSERT_EQ(copy.replace("app.lua", "\"file://app_supervisor.lua\"", "\"file://pipe.cpf\""), 1);
  const Outcome r = itasc({"check", copy.path("app.lua")}, kDeadline);
  EXPECT_FALSE(r.timed_out);
  EXPECT_EQ(r.status, 1);
  const std::string fifo = "'" + copy.path("pipe.cpf") + "' is a FIFO, not a file";
  EXPECT_NE(r.out.find("err@ app.fsm.fsm: " + fifo), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("err@ app.setpoint_generators[1].config[1]: " + fifo), std::string::npos)
      << r.out;
}

}  // namespace
}  // namespace itasc::security
