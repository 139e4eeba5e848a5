#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <sstream>

#include "itasc/core/diagnostic.hpp"
#include "itasc/core/source.hpp"

namespace itasc {
namespace {

TEST(Diagnostic, PaperFormWithLocationInFront) {
  Diagnostic d{Severity::Error, "app.itasc.tasks[1].ame",
               "illegal field 'ame' in sealed dict (value: pull_drawer_handle)",
               {"examples/02_open_drawer/tasks.lua", 4, 0}, "did you mean 'name'?"};
  EXPECT_EQ(format_line(d),
            "examples/02_open_drawer/tasks.lua:4: err@ app.itasc.tasks[1].ame: illegal field 'ame' in "
            "sealed dict (value: pull_drawer_handle)");
}

TEST(Diagnostic, EmptyPathAsInThePaper) {
  Diagnostic d{Severity::Error, "", "duplicate use of name pr2", {}, ""};
  EXPECT_EQ(format_line(d), "err@ : duplicate use of name pr2");
}

TEST(Diagnostic, WarningTag) {
  Diagnostic d{Severity::Warning, "app.itasc.dsl_version", "x", {}, ""};
  EXPECT_EQ(format_line(d), "warn@ app.itasc.dsl_version: x");
}

TEST(Diagnostic, TextQuotesTheSourceLineAndTheHelp) {
  ASSERT_TRUE(read_file("tests/core/data/three_lines.txt"));  // only files read are quoted
  Diagnostics ds;
  ds.error("app.a", "bad", {"tests/core/data/three_lines.txt", 2, 3}, "did you mean 'b'?");
  std::ostringstream out;
  render_text(out, ds);
  EXPECT_EQ(out.str(),
            "tests/core/data/three_lines.txt:2: err@ app.a: bad\n"
            "  2 | second line\n"
            "    |   ^\n"
            "  help: did you mean 'b'?\n");
}

TEST(Diagnostic, ALongQuotedLineIsCutAroundTheCaret) {
  const std::string path = "/tmp/itasc_long_line_" + std::to_string(::getpid()) + ".lua";
  const std::string text = std::string(300, 'a') + "X" + std::string(300, 'b');
  std::FILE* f = std::fopen(path.c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fputs((text + "\n").c_str(), f);
  std::fclose(f);
  ASSERT_TRUE(read_file(path));
  Diagnostics ds;
  ds.error("app", "here", {path, 1, 301});
  std::ostringstream out;
  render_text(out, ds);
  std::remove(path.c_str());
  EXPECT_EQ(out.str(), path + ":1: err@ app: here\n  1 | ..." + std::string(53, 'a') + "X" +
                           std::string(106, 'b') + "...\n    | " + std::string(56, ' ') + "^\n");
}

TEST(Diagnostic, TerminalEscapeShowsWhatATerminalWouldObey) {
  EXPECT_EQ(terminal_escape("a\x1b[31mb\x07\x7f\n\t"), "a\\x1b[31mb\\x07\\x7f\\n\\t");
  EXPECT_EQ(terminal_escape("\xC2\x9B \xE2\x80\xAE \xE2\x81\xA6"), "\\u{009b} \\u{202e} \\u{2066}");
  EXPECT_EQ(terminal_escape("\xff \xC0\xAF \xED\xA0\x80"), "\\xff \\xc0\\xaf \\xed\\xa0\\x80");
  EXPECT_EQ(terminal_escape("d\xC3\xA9j\xC3\xA0 vu \xE2\x86\x92 ok"),
            "d\xC3\xA9j\xC3\xA0 vu \xE2\x86\x92 ok");
}

TEST(Diagnostic, JsonEscapeIsValidUtf8) {
  EXPECT_EQ(json_escape("a\xff\"\x01\xE2\x80\xAE\xC3\xA9"),
            "a\xEF\xBF\xBD\\\"\\u0001\\u202e\xC3\xA9");
}

TEST(Diagnostic, JsonCarriesEveryField) {
  Diagnostics ds;
  ds.error("app.x", "say \"hi\"", {"f.lua", 3, 7}, "h");
  ds.warning("", "w");
  std::ostringstream out;
  render_json(out, ds);
  EXPECT_EQ(out.str(),
            "{\"diagnostics\":[\n"
            "  {\"severity\":\"err\",\"path\":\"app.x\",\"message\":\"say \\\"hi\\\"\",\"file\":\"f.lua\","
            "\"line\":3,\"column\":7,\"help\":\"h\"},\n"
            "  {\"severity\":\"warn\",\"path\":\"\",\"message\":\"w\",\"file\":null,\"line\":null,"
            "\"column\":null,\"help\":null}\n"
            "],\"errors\":1,\"warnings\":1}\n");
}

}  // namespace
}  // namespace itasc
