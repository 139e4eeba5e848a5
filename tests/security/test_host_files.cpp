// Class "host files read and printed" (issue 20): a model may make itasc read and quote only
// files in its own folder (and the shipped robots/ and fsm/), whatever it writes: `..`, absolute
// paths, symlinks to files or folders outside, a NUL in a name, positions forged in an error
// message or a chunk name. A canary file beside the model folder must never reach the output.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <string>

#include "hostile.hpp"
#include "support.hpp"

namespace itasc::security {
namespace {

namespace fs = std::filesystem;

// The drawer example copied to <root>/model, a canary beside it at <root>/canary.*.
class HostFiles : public ::testing::Test {
 protected:
  HostFiles() : copy_("examples/02_open_drawer", "sec_host_" + tag(), "model") {
    const std::string body =
        std::string(kCanary) + " first line of a secret\n" + kCanary + " second\n";
    write_file(copy_.root() / "canary.txt", body);
    write_file(copy_.root() / "canary.lua", "error('" + std::string(kCanary) + " ran')\n");
    write_file(copy_.root() / "canary.urdf", "<robot name='" + std::string(kCanary) + "'/>\n");
    write_file(copy_.root() / "canary.cpf",
               "<properties><simple name='" + std::string(kCanary) +
                   "' type='double'><value>1</value></simple></properties>\n");
  }
  static std::string tag() {
    return ::testing::UnitTest::GetInstance()->current_test_info()->name();
  }
  std::string model(const std::string& f) const { return copy_.path(f); }
  std::string canary(const std::string& ext = "txt") const {
    return (copy_.root() / ("canary." + ext)).string();
  }
  // `itasc check` on the copy, text and json: exit 1 and never a canary.
  Outcome check(int expected_status = 1) {
    const Outcome json = itasc({"check", model("app.lua"), "--format", "json"});
    EXPECT_EQ(json.all().find(kCanary), std::string::npos) << json.all();
    EXPECT_EQ(json.status, expected_status);
    const Outcome r = itasc({"check", model("app.lua")});
    EXPECT_EQ(r.all().find(kCanary), std::string::npos) << r.all();
    EXPECT_EQ(r.status, expected_status) << r.all();
    EXPECT_FALSE(r.timed_out);
    return r;
  }
  // Replaces `from` by `to` in `file` and returns the line it is on.
  int edit(const std::string& file, const std::string& from, const std::string& to) {
    const int n = line_of(copy_.dir() / file, from);
    EXPECT_EQ(copy_.replace(file, from, to), 1) << from;
    return n;
  }

  testing::ModelCopy copy_;
};

const char* const kOutsideHelp =
    "  help: a model reads files only inside its own folder (and the shipped robots/ and fsm/ "
    "folders); copy the file next to the model\n";

TEST_F(HostFiles, ConfigFileByDotDot) {
  const int n = edit("app.lua", "\"file://approach_traj_gen.cpf\"", "\"file://../canary.txt\"");
  const Outcome r = check();
  EXPECT_EQ(line(r.out, 0), model("app.lua") + ":" + std::to_string(n) +
                                ": err@ app.setpoint_generators[1].config[1]: file "
                                "'file://../canary.txt' is outside the model's folder");
  EXPECT_NE(r.out.find(kOutsideHelp), std::string::npos) << r.out;
}

TEST_F(HostFiles, ConfigFileByAbsolutePathAndByFileUriWithThreeSlashes) {
  edit("app.lua", "\"file://approach_traj_gen.cpf\"", "\"file://" + canary("cpf") + "\"");
  edit("app.lua", "\"file://desired_jnt_config.cpf\"", "\"file:///etc/passwd\"");
  const Outcome r = check();
  EXPECT_NE(r.out.find("err@ app.setpoint_generators[1].config[1]: file 'file://" + canary("cpf") +
                       "' is outside the model's folder"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("err@ app.setpoint_generators[3].config[1]: file 'file:///etc/passwd' is "
                       "outside the model's folder"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("root:"), std::string::npos);
}

TEST_F(HostFiles, SymlinkToAFileOrAFolderOutside) {
  fs::create_symlink(canary("cpf"), copy_.dir() / "innocent.cpf");
  fs::create_symlink(copy_.root(), copy_.dir() / "up");
  fs::create_symlink(copy_.root() / "gone.cpf", copy_.dir() / "dangling.cpf");
  edit("app.lua", "\"file://approach_traj_gen.cpf\"", "\"file://innocent.cpf\"");
  edit("app.lua", "\"file://open_drawer_traj_gen.cpf\"", "\"file://up/canary.cpf\"");
  edit("app.lua", "\"file://desired_jnt_config.cpf\"", "\"file://dangling.cpf\"");
  const Outcome r = check();
  for (const char* ref : {"file://innocent.cpf", "file://up/canary.cpf", "file://dangling.cpf"}) {
    EXPECT_NE(r.out.find(std::string("file '") + ref + "' is outside the model's folder"),
              std::string::npos)
        << ref << "\n"
        << r.out;
  }
}

TEST_F(HostFiles, StatechartAndDriverFiles) {
  const int fsm = edit("app.lua", "\"file://app_supervisor.lua\"", "\"file://../canary.lua\"");
  const int drv = edit("app.lua", "\"file://pr2driver.lua\"", "\"file://../canary.lua\"");
  const Outcome r = check();
  EXPECT_NE(
      r.out.find(model("app.lua") + ":" + std::to_string(fsm) +
                 ": err@ app.fsm.fsm: file 'file://../canary.lua' is outside the model's folder"),
      std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find(model("app.lua") + ":" + std::to_string(drv) +
                       ": err@ app.drivers[1].file: file 'file://../canary.lua' is outside the "
                       "model's folder"),
            std::string::npos)
      << r.out;
}

TEST_F(HostFiles, UrdfPropertyInlineAndInACpfFile) {
  edit("itasc.lua", "config = {\"file://pr2robot.cpf\"}",
       "config = {\"file://pr2robot.cpf\", {urdf = \"file://../canary.urdf\"}}");
  const Outcome inline_ref = check();
  EXPECT_NE(inline_ref.out.find("file 'file://../canary.urdf' is outside the model's folder"),
            std::string::npos)
      << inline_ref.out;
  // The same reference from inside the robot's .cpf file, which the model check cannot see.
  edit("itasc.lua", ", {urdf = \"file://../canary.urdf\"}}", "}");
  copy_.replace("pr2robot.cpf", "<properties>",
                "<properties>\n  <simple name=\"urdf\" type=\"string\"><value>file://" +
                    canary("urdf") + "</value></simple>");
  const Outcome in_cpf = check();
  EXPECT_NE(in_cpf.out.find(
                "err@ app.itasc.robots[1].config[1].urdf: urdf of robot 'pr2': file 'file://" +
                canary("urdf") + "' is outside the model's folder"),
            std::string::npos)
      << in_cpf.out;
}

TEST_F(HostFiles, IncludeByDotDotAbsoluteSymlinkAndNul) {
  fs::create_symlink(copy_.root(), copy_.dir() / "up");
  for (const std::string& target :
       {std::string("'../canary.lua'"), "'" + canary("lua") + "'", std::string("'up/canary.lua'"),
        std::string("'file://../canary.lua'")}) {
    write_file(copy_.dir() / "app.lua", "include " + target + "\n");
    const Outcome r = check();
    EXPECT_EQ(r.out, model("app.lua") + ":1: err@ app: include of " + target +
                         " outside the model's folder is not allowed\n  1 | include " + target +
                         "\n" + model("app.lua") + ": 1 error, 0 warnings\n");
  }
  // A NUL would cut "itasc.lua\0../canary.lua" to itasc.lua at the system call.
  write_file(copy_.dir() / "app.lua", "include('itasc.lua\\0../canary.lua')\n");
  const Outcome nul = check();
  EXPECT_EQ(line(nul.out, 0), model("app.lua") +
                                  ":1: err@ app: cannot include: file name "
                                  "'itasc.lua\\x00../canary.lua' contains a NUL byte");
}

TEST_F(HostFiles, NulInAConfigReference) {
  edit("app.lua", "\"file://approach_traj_gen.cpf\"",
       "\"file://approach_traj_gen.cpf\\0../../canary.cpf\"");
  const Outcome r = check();
  EXPECT_NE(r.out.find("err@ app.setpoint_generators[1].config[1]: file name "
                       "'file://approach_traj_gen.cpf\\x00../../canary.cpf' contains a NUL byte"),
            std::string::npos)
      << r.out;
}

TEST_F(HostFiles, AForgedPositionInAnErrorMessageQuotesNothingOfThatFile) {
  // Lua's error() with level 0 adds no position: the model writes one of its own.
  write_file(copy_.dir() / "app.lua", "-- line 1\nerror('" + canary() + ":1: gotcha', 0)\n");
  const Outcome r = check();
  EXPECT_EQ(r.out, model("app.lua") + ":2: err@ app: " + canary() + ":1: gotcha\n  2 | error('" +
                       canary() + ":1: gotcha', 0)\n" + model("app.lua") +
                       ": 1 error, 0 warnings\n");
}

TEST_F(HostFiles, AForgedPositionInTheModelsOwnFileIsNotTakenEither) {
  // "@1:" is how the sandbox names the model's own file: a line it did not fail on is not taken.
  write_file(copy_.dir() / "app.lua", "local secret = 'line 1'\nerror('@1:1: not here', 0)\n");
  const Outcome r = check();
  EXPECT_EQ(line(r.out, 0),
            model("app.lua") + ":2: err@ app: " + model("app.lua") + ":1: not here");
  EXPECT_EQ(line(r.out, 1), "  2 | error('@1:1: not here', 0)");
}

TEST_F(HostFiles, AChunkNamedAfterAHostFileQuotesNothingOfIt) {
  write_file(copy_.dir() / "app.lua", "local f = load('local t = nil\\nreturn t.x', '=" + canary() +
                                          "')\n\nlocal v = f()\nreturn v\n");
  const Outcome r = check();
  // The position is the model's line that called the chunk, not line 2 of the canary (whose
  // name Lua cuts to 60 characters in the message).
  const std::string first = line(r.out, 0);
  EXPECT_EQ(first.rfind(model("app.lua") + ":3: err@ app: /", 0), 0u) << first;
  EXPECT_NE(first.find(":2: attempt to index a nil value (local 't')"), std::string::npos) << first;
  EXPECT_EQ(line(r.out, 1), "  3 | local v = f()");
  // And an error raised with the chunk's syntax error as its message.
  write_file(copy_.dir() / "app.lua",
             "local f, e = load('x = = 1', '=" + canary() + "')\nerror(e, 0)\n");
  const Outcome syntax = check();
  const std::string s0 = line(syntax.out, 0);
  EXPECT_EQ(s0.rfind(model("app.lua") + ":2: err@ app: /", 0), 0u) << s0;
  EXPECT_NE(s0.find(":1: unexpected symbol near '='"), std::string::npos) << s0;
  EXPECT_EQ(line(syntax.out, 1), "  2 | error(e, 0)");
}

TEST_F(HostFiles, ASyntaxErrorInAnIncludedFileIsQuotedFromThatFile) {
  // The position Lua's parser gives for a file the sandbox loaded is the one legitimate source.
  write_file(copy_.dir() / "part.lua", "local t = {\n  x = = 2 }\n");
  write_file(copy_.dir() / "app.lua", "include 'part.lua'\n");
  const Outcome r = check();
  EXPECT_EQ(r.out, model("part.lua") +
                       ":2: err@ app: syntax error: unexpected symbol near '='\n"
                       "  2 |   x = = 2 }\n" +
                       model("app.lua") + ": 1 error, 0 warnings\n");
}

}  // namespace
}  // namespace itasc::security
