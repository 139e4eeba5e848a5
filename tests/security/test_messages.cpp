// Class "messages" (issue 20): every diagnostic has a line where one exists (an error object
// that is no message, memory exhausted), an unreadable model file exits 2, output is safe for a
// terminal (control characters and bidi overrides from the model escaped) and for a parser (JSON
// always valid UTF-8), and a quoted source line is cut to a sensible width.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "hostile.hpp"

namespace itasc::security {
namespace {

namespace fs = std::filesystem;

bool valid_utf8(const std::string& s) {
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::size_t n = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
    if (n == 0 || i + n > s.size()) return false;
    for (std::size_t k = 1; k < n; ++k) {
      if ((static_cast<unsigned char>(s[i + k]) & 0xC0) != 0x80) return false;
    }
    i += n;
  }
  return true;
}

bool has_raw_control(const std::string& s) {
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if ((c < 0x20 && c != '\n' && c != '\t') || c == 0x7f) return true;
  }
  return s.find("\xE2\x80\xAE") != std::string::npos || s.find("\xC2\x9B") != std::string::npos;
}

class Messages : public ::testing::Test {
 protected:
  Messages() {
    dir_ = fs::temp_directory_path() /
           ("itasc_sec_msg_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  ~Messages() override { fs::remove_all(dir_); }

  std::string app() const { return (dir_ / "app.lua").string(); }
  std::string at(int n) const { return app() + ":" + std::to_string(n) + ": err@ app: "; }
  Outcome check(const std::string& source, const std::vector<std::string>& extra = {}) {
    write_file(dir_ / "app.lua", source);
    std::vector<std::string> args{"check", app()};
    args.insert(args.end(), extra.begin(), extra.end());
    Outcome r = itasc(args);
    EXPECT_EQ(r.status, 1) << r.all();
    EXPECT_FALSE(has_raw_control(r.all())) << r.all();
    return r;
  }

  fs::path dir_;
};

TEST_F(Messages, AnErrorObjectThatIsNoMessageHasItsLine) {
  for (const auto& [raise, type] :
       {std::pair{"error({code = 7})", "table"}, std::pair{"error()", "nil"},
        std::pair{"error(true)", "boolean"}, std::pair{"error(print)", "function"}}) {
    const Outcome r = check(std::string("local x = 1\n") + raise + "\n");
    EXPECT_EQ(r.out, at(2) + "error raised with a " + type + " value instead of a message\n  2 | " +
                         raise + "\n  help: raise errors with error(\"what went wrong\")\n" +
                         app() + ": 1 error, 0 warnings\n");
  }
  // Its __tostring is the model's code: never run (here it would loop).
  const Outcome r = check(
      "local t = setmetatable({}, {__tostring = function() while true do end end})\n"
      "error(t)\n");
  EXPECT_EQ(line(r.out, 0), at(2) + "error raised with a table value instead of a message");
  const Outcome number = check("error(42)\n");
  EXPECT_EQ(line(number.out, 0), at(1) + "42");
}

TEST_F(Messages, MemoryExhaustedHasItsLine) {
  const Outcome one = check("local big = ('x'):rep(1 << 20)\n\nlocal s = big:rep(64)\n");
  EXPECT_EQ(line(one.out, 0), at(3) + "memory limit of 16 MiB exceeded");
  EXPECT_EQ(line(one.out, 1), "  3 | local s = big:rep(64)");
  const Outcome concat = check("local s = ('x'):rep(6 << 20)\nlocal t = s .. s .. s\n");
  EXPECT_EQ(line(concat.out, 0), at(2) + "memory limit of 16 MiB exceeded");
}

TEST_F(Messages, AnUnreadableModelFileExitsTwo) {
  for (const std::string& f : {dir_.string(), std::string("/proc/self/status"),
                               std::string("/dev/null"), (dir_ / "missing.lua").string()}) {
    const Outcome r = itasc({"check", f});
    EXPECT_EQ(r.status, 2) << f << ": " << r.all();
    EXPECT_EQ(line(r.out, 0), "err@ : cannot read model file " + f);
    const Outcome run = itasc({"run", f, "--duration", "0.01"});
    EXPECT_EQ(run.status, 2) << f << ": " << run.all();
  }
}

TEST_F(Messages, ControlCharactersFromTheModelAreEscaped) {
  // Clearing the screen, recolouring, a bidi override that reverses what follows, a C1 CSI.
  const Outcome r = check("error('\\27[2J\\27[31mred \\u{202E}txt.exe \\u{9B}31m \\7 bell')\n");
  EXPECT_EQ(line(r.out, 0),
            at(1) + "\\x1b[2J\\x1b[31mred \\u{202e}txt.exe \\u{009b}31m \\x07 bell");
  EXPECT_EQ(line(r.out, 1),
            "  1 | error('\\27[2J\\27[31mred \\u{202E}txt.exe \\u{9B}31m \\7 bell')");
  // In the source line itself, and in print() output on stderr.
  const Outcome quoted = check("error('x') -- \x1b[8m hidden\n");
  EXPECT_EQ(line(quoted.out, 1), "  1 | error('x') -- \\x1b[8m hidden");
  const Outcome printed = check("print('a\\27[2Jb', '\\0')\nerror('after print')\n");
  EXPECT_EQ(printed.err, "a\\x1b[2Jb\t\\x00\n");
}

TEST_F(Messages, AModelFileNamedWithControlCharacters) {
  const fs::path evil = dir_ / "evil\x1b[31m.lua";
  write_file(evil, "error('x')\n");
  const Outcome r = itasc({"check", evil.string()});
  EXPECT_EQ(r.status, 1);
  EXPECT_FALSE(has_raw_control(r.all())) << r.all();
  EXPECT_EQ(line(r.out, 0), dir_.string() + "/evil\\x1b[31m.lua:1: err@ app: x");
}

TEST_F(Messages, JsonIsValidUtf8WhateverTheModelWrites) {
  const Outcome r =
      check("error('bad \\xff\\xfe bytes \\xed\\xa0\\x80 and \\27 esc')\n", {"--format", "json"});
  EXPECT_TRUE(valid_utf8(r.out)) << r.out;
  EXPECT_NE(r.out.find("\"message\":\"bad \xEF\xBF\xBD\xEF\xBF\xBD bytes \xEF\xBF\xBD\xEF\xBF\xBD"
                       "\xEF\xBF\xBD and \\u001b esc\""),
            std::string::npos)
      << r.out;
}

TEST_F(Messages, AQuotedLineIsCutToAReadableWidth) {
  const std::string filler(5000, ' ');
  const Outcome r = check("local x = 1" + filler + "; error('far away')\n");
  EXPECT_EQ(line(r.out, 0), at(1) + "far away");
  const std::string quoted = line(r.out, 1);
  EXPECT_EQ(quoted, "  1 | local x = 1" + std::string(160 - 11, ' ') + "...");
}

}  // namespace
}  // namespace itasc::security
