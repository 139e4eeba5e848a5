// scripts/model_lines.sh, the count of an application's model lines (the DSL paper's Table I):
// non-blank, non-comment lines of its Lua models, statecharts and .cpf files. Judged on files
// written here line by line, each line's kind known, so the expected count is the rule itself.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "support.hpp"

namespace {

namespace fs = std::filesystem;

// Runs the script; its standard output and exit status.
std::pair<std::string, int> count(const std::string& args) {
  const std::string cmd =
      "sh " + itasc::testing::source_path("scripts/model_lines.sh") + " " + args + " 2>&1";
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return {"", -1};
  char buf[256];
  while (std::fgets(buf, sizeof buf, p) != nullptr) out += buf;
  const int status = pclose(p);
  return {out, WIFEXITED(status) ? WEXITSTATUS(status) : -1};
}

class ModelLines : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("itasc_model_lines_" + std::to_string(getpid()));
    fs::create_directories(dir / "sub");
    // 5 counted lines: the code, the code with a trailing comment, the line after a block
    // comment closes, the string holding "--", and the return.
    std::ofstream(dir / "app.lua") << "-- a comment\n"
                                      "\n"
                                      "   \t\n"
                                      "local x = 1\n"
                                      "local y = 2 -- trailing comment\n"
                                      "--[[ a block\n"
                                      "   still comment\n"
                                      "]] local z = 3\n"
                                      "--[==[ long ]] still\n"
                                      "]==]\n"
                                      "local s = \"-- not a comment\"\n"
                                      "    -- indented comment\n"
                                      "return x\n";
    // 4 counted: <properties>, the <simple> with a trailing comment, its <value> line, </properties>.
    std::ofstream(dir / "sub" / "gains.cpf") << "<!-- a comment -->\n"
                                                "<properties>\n"
                                                "<!-- a comment\n"
                                                "     over lines -->\n"
                                                "  <simple name=\"Kp\" type=\"double\"> <!-- c -->\n"
                                                "    <description>documentation</description>\n"
                                                "    <value>2</value></simple>\n"
                                                "\n"
                                                "</properties>\n";
    std::ofstream(dir / "README.md") << "not a model file\n";
  }
  void TearDown() override { fs::remove_all(dir); }
  fs::path dir;
};

TEST_F(ModelLines, CountsCodeNotCommentsBlanksOrDocumentation) {
  EXPECT_EQ(count((dir / "app.lua").string()), std::make_pair(std::string("5\n"), 0));
  EXPECT_EQ(count((dir / "sub" / "gains.cpf").string()), std::make_pair(std::string("4\n"), 0));
}

TEST_F(ModelLines, AFolderIsItsLuaAndCpfFilesBelowIt) {
  EXPECT_EQ(count(dir.string()), std::make_pair(std::string("9\n"), 0));
  // -v: one line per file, then the total.
  const auto [out, code] = count("-v " + dir.string());
  EXPECT_EQ(code, 0);
  EXPECT_EQ(out, "5 " + (dir / "app.lua").string() + "\n4 " + (dir / "sub" / "gains.cpf").string() +
                     "\n9\n");
  // Files and folders mixed: the sum.
  EXPECT_EQ(count((dir / "sub").string() + " " + (dir / "app.lua").string()).first, "9\n");
}

TEST_F(ModelLines, SaysWhatIsWrongWithItsArguments) {
  EXPECT_EQ(count((dir / "missing.lua").string()),
            std::make_pair("model_lines.sh: no such file or folder: " + (dir / "missing.lua").string() +
                               "\n",
                           2));
  EXPECT_EQ(count("").second, 2);
  fs::create_directories(dir / "empty");
  EXPECT_EQ(count((dir / "empty").string()).second, 2);
}

}  // namespace
