#include <gtest/gtest.h>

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
