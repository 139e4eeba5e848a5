// A scripted LSP client against `itasc lsp`: in process (Server::handle) for the features, and
// through the real binary over pipes for the framing and the hostile inputs.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "itasc/lsp/server.hpp"
#include "support.hpp"

namespace itasc::lsp {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The drawer example copied to a fresh folder, so edits and paths are the test's own.
class Lsp : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("itasc_lsp_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::copy(fs::path(itasc::testing::source_dir()) / "examples/02_open_drawer", dir_,
             fs::copy_options::recursive);
    dir_ = fs::canonical(dir_);
    send({{"jsonrpc", "2.0"},
          {"id", 1},
          {"method", "initialize"},
          {"params", {{"capabilities", json::object()}}}});
    send({{"jsonrpc", "2.0"}, {"method", "initialized"}, {"params", json::object()}});
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::vector<json> send(const json& msg) {
    std::vector<json> out;
    for (const std::string& s : server_.handle(msg.dump())) out.push_back(json::parse(s));
    return out;
  }
  std::string uri(const std::string& file) const { return "file://" + (dir_ / file).string(); }
  std::vector<json> open(const std::string& file, const std::string& text) {
    return send(
        {{"jsonrpc", "2.0"},
         {"method", "textDocument/didOpen"},
         {"params",
          {{"textDocument",
            {{"uri", uri(file)}, {"languageId", "lua"}, {"version", 1}, {"text", text}}}}}});
  }
  std::vector<json> change(const std::string& file, const std::string& text, int version = 2) {
    return send({{"jsonrpc", "2.0"},
                 {"method", "textDocument/didChange"},
                 {"params",
                  {{"textDocument", {{"uri", uri(file)}, {"version", version}}},
                   {"contentChanges", {{{"text", text}}}}}}});
  }
  json request(const std::string& method, const std::string& file, int line, int character) {
    const auto out = send({{"jsonrpc", "2.0"},
                           {"id", ++id_},
                           {"method", method},
                           {"params",
                            {{"textDocument", {{"uri", uri(file)}}},
                             {"position", {{"line", line}, {"character", character}}}}}});
    for (const json& m : out) {
      if (m.contains("id") && m["id"] == id_) return m;
    }
    ADD_FAILURE() << "no reply to " << method;
    return {};
  }
  // The diagnostics published for `file` among `out`; null when none were published for it.
  json diagnostics_for(const std::vector<json>& out, const std::string& file) {
    json found;
    for (const json& m : out) {
      if (m.value("method", "") == "textDocument/publishDiagnostics" &&
          m["params"]["uri"] == uri(file)) {
        found = m["params"]["diagnostics"];
      }
    }
    return found;
  }
  static std::vector<std::string> labels(const json& reply) {
    std::vector<std::string> v;
    for (const json& i : reply["result"]) v.push_back(i["label"]);
    return v;
  }

  Server server_;
  fs::path dir_;
  int id_ = 100;
};

TEST_F(Lsp, OpeningTheDrawerModelPublishesNoDiagnostics) {
  const auto out = open("app.lua", read(dir_ / "app.lua"));
  const json d = diagnostics_for(out, "app.lua");
  ASSERT_TRUE(d.is_array()) << "no publishDiagnostics for the opened file";
  EXPECT_TRUE(d.empty()) << d.dump(2);
}

TEST_F(Lsp, AMisspelledFieldInTheUnsavedBufferIsUnderlinedWithItsHelp) {
  open("app.lua", read(dir_ / "app.lua"));
  std::string tasks = read(dir_ / "tasks.lua");
  open("tasks.lua", tasks);
  const std::string from = "    name = \"pull_drawer_handle\"";
  const std::size_t at = tasks.find(from);
  ASSERT_NE(at, std::string::npos);
  tasks.replace(at, from.size(), "    ame = \"pull_drawer_handle\"");
  const auto out = change("tasks.lua", tasks);
  const json d = diagnostics_for(out, "tasks.lua");
  ASSERT_TRUE(d.is_array());
  const json* illegal = nullptr;
  for (const json& x : d) {
    if (x["message"].get<std::string>().find("illegal field") != std::string::npos) illegal = &x;
  }
  ASSERT_NE(illegal, nullptr) << d.dump(2);
  EXPECT_EQ((*illegal)["message"],
            "err@ app.itasc.tasks[1].ame: illegal field 'ame' in sealed dict (value: "
            "pull_drawer_handle)\nhelp: did you mean 'name'?");
  EXPECT_EQ((*illegal)["severity"], 1);
  // Line 7 of tasks.lua, the whole key `ame` underlined.
  EXPECT_EQ((*illegal)["range"]["start"], json({{"line", 6}, {"character", 4}}));
  EXPECT_EQ((*illegal)["range"]["end"], json({{"line", 6}, {"character", 7}}));
  // The disk file was not touched, and fixing the buffer clears the file's diagnostics.
  EXPECT_NE(read(dir_ / "tasks.lua").find(from), std::string::npos);
  const auto fixed = change("tasks.lua", read(dir_ / "tasks.lua"), 3);
  const json cleared = diagnostics_for(fixed, "tasks.lua");
  ASSERT_TRUE(cleared.is_array());
  EXPECT_TRUE(cleared.empty()) << cleared.dump(2);
}

TEST_F(Lsp, CompletionOffersATasksFieldsAndTheFramesOfARobot) {
  open("app.lua", read(dir_ / "app.lua"));
  std::string tasks = read(dir_ / "tasks.lua");
  open("tasks.lua", tasks);
  // Inside `Task{` at line 7 (0-based 6), column 4.
  const auto fields = labels(request("textDocument/completion", "tasks.lua", 6, 4));
  for (const char* f : {"name", "vkc", "cc", "fsm", "uri", "dsl_version"}) {
    EXPECT_NE(std::find(fields.begin(), fields.end(), f), fields.end()) << f;
  }
  EXPECT_EQ(std::find(fields.begin(), fields.end(), "priority"), fields.end());

  std::string itasc = read(dir_ / "itasc.lua");
  const std::string gripper = "\"pr2.r_gripper_tool_frame\"";
  const std::size_t at = itasc.find(gripper);
  ASSERT_NE(at, std::string::npos);
  itasc.replace(at, gripper.size(), "\"pr2.");
  open("itasc.lua", itasc);
  // The cursor right after `"pr2.` (o2 = ... is written through a local here: find the line).
  std::size_t line = 0, col = 0;
  {
    std::istringstream s(itasc);
    std::string l;
    for (std::size_t n = 0; std::getline(s, l); ++n) {
      if (const auto p = l.find("\"pr2."); p != std::string::npos) {
        line = n;
        col = p + 5;
        break;
      }
    }
  }
  // The frames come from the last model that checked clean (before this edit broke it).
  const auto frames = labels(request("textDocument/completion", "itasc.lua", static_cast<int>(line),
                                     static_cast<int>(col)));
  EXPECT_NE(std::find(frames.begin(), frames.end(), "pr2.r_gripper_tool_frame"), frames.end());
  EXPECT_NE(std::find(frames.begin(), frames.end(), "pr2.l_gripper_tool_frame"), frames.end());
}

TEST_F(Lsp, HoverExplainsAFieldAndDefinitionFindsFilesAndTasks) {
  open("app.lua", read(dir_ / "app.lua"));
  const std::string itasc = read(dir_ / "itasc.lua");
  open("itasc.lua", itasc);
  std::istringstream s(itasc);
  std::string l;
  int prio_line = -1, prio_col = 0, task_line = -1, task_col = 0;
  for (int n = 0; std::getline(s, l); ++n) {
    if (prio_line < 0 && l.find("priority") != std::string::npos &&
        l.find("--") == std::string::npos) {
      prio_line = n;
      prio_col = static_cast<int>(l.find("priority")) + 2;
    }
    if (task_line < 0 && l.find("task = \"pull_drawer_handle\"") != std::string::npos) {
      task_line = n;
      task_col = static_cast<int>(l.find("pull_drawer_handle")) + 3;
    }
  }
  ASSERT_GE(prio_line, 0);
  const json h = request("textDocument/hover", "itasc.lua", prio_line, prio_col);
  const std::string md = h["result"]["contents"]["value"];
  EXPECT_NE(md.find("**TaskSetting.priority**"), std::string::npos) << md;
  EXPECT_NE(md.find("1 the most important"), std::string::npos) << md;

  ASSERT_GE(task_line, 0);
  const json d = request("textDocument/definition", "itasc.lua", task_line, task_col);
  EXPECT_EQ(d["result"]["uri"], uri("tasks.lua"));
  EXPECT_EQ(d["result"]["range"]["start"], json({{"line", 6}, {"character", 12}}));

  const std::string app = read(dir_ / "app.lua");
  std::istringstream a(app);
  for (int n = 0; std::getline(a, l); ++n) {
    if (const auto p = l.find("file://app_supervisor.lua"); p != std::string::npos) {
      const json f = request("textDocument/definition", "app.lua", n, static_cast<int>(p) + 9);
      EXPECT_EQ(f["result"]["uri"], uri("app_supervisor.lua"));
      break;
    }
  }
}

TEST_F(Lsp, DocumentSymbolsAreTheApplicationsEntities) {
  const std::string tasks = read(dir_ / "tasks.lua");
  open("tasks.lua", tasks);
  const json r = request("textDocument/documentSymbol", "tasks.lua", 0, 0);
  std::vector<std::string> names;
  for (const json& s : r["result"]) names.push_back(s["name"]);
  EXPECT_EQ(names, (std::vector<std::string>{"pull_drawer_handle", "open_drawer",
                                             "avoid_joint_limits", "keep_joint_config"}));
}

TEST_F(Lsp, BadInputIsAnsweredAndTheServerStaysUp) {
  open("app.lua", read(dir_ / "app.lua"));
  // A half-typed file: a syntax error at its line, nothing else happens.
  auto out = change("app.lua", "return Application {\n  name = \"x\",\n  itasc = \n");
  json d = diagnostics_for(out, "app.lua");
  ASSERT_TRUE(d.is_array());
  ASSERT_FALSE(d.empty());
  EXPECT_NE(d[0]["message"].get<std::string>().find("err@"), std::string::npos);
  // A model that never ends: the sandbox's budget ends it, with a diagnostic.
  const auto t0 = std::chrono::steady_clock::now();
  out = change("app.lua", "while true do end\nreturn Application{}\n", 3);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(10));
  d = diagnostics_for(out, "app.lua");
  ASSERT_TRUE(d.is_array());
  ASSERT_FALSE(d.empty());
  // Not JSON, not an object, a request without a method, an unknown method, missing params.
  EXPECT_EQ(json::parse(server_.handle("{not json")[0])["error"]["code"], -32700);
  EXPECT_EQ(json::parse(server_.handle("[1,2]")[0])["error"]["code"], -32600);
  EXPECT_EQ(send({{"jsonrpc", "2.0"}, {"id", 7}})[0]["error"]["code"], -32600);
  EXPECT_EQ(send({{"jsonrpc", "2.0"}, {"id", 8}, {"method", "no/such"}})[0]["error"]["code"],
            -32601);
  EXPECT_EQ(send({{"jsonrpc", "2.0"},
                  {"id", 9},
                  {"method", "textDocument/hover"},
                  {"params", 3}})[0]["error"]["code"],
            -32603);
  // Still answering.
  const json s = request("textDocument/documentSymbol", "app.lua", 0, 0);
  EXPECT_TRUE(s["result"].is_array());
  send({{"jsonrpc", "2.0"}, {"id", 10}, {"method", "shutdown"}});
  send({{"jsonrpc", "2.0"}, {"method", "exit"}});
  EXPECT_TRUE(server_.exited());
  EXPECT_EQ(server_.exit_code(), 0);
}

// The real binary over pipes: framing, a garbage header, an oversized message, then a clean
// shutdown with exit status 0.
TEST(LspBinary, FramingAndShutdownOverStdio) {
  const fs::path dir = fs::temp_directory_path() / ("itasc_lsp_bin_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path in = dir / "in", out = dir / "out";
  {
    std::ofstream f(in, std::ios::binary);
    f << "Content-Length: nonsense\r\n\r\n";
    f << frame(R"({"jsonrpc":"2.0","id":1,"method":"initialize","params":{}})");
    f << frame("{broken");
    f << "Content-Length: 999999999999\r\n\r\n";  // larger than the limit: skipped (input ends)
    f.close();
  }
  { std::ofstream f(in, std::ios::binary | std::ios::app); }
  // A second script: initialize, shutdown, exit.
  const fs::path in2 = dir / "in2";
  {
    std::ofstream f(in2, std::ios::binary);
    f << frame(R"({"jsonrpc":"2.0","id":1,"method":"initialize","params":{}})");
    f << frame(R"({"jsonrpc":"2.0","id":2,"method":"shutdown"})");
    f << frame(R"({"jsonrpc":"2.0","method":"exit"})");
  }
  const std::string bin = itasc::testing::itasc_binary();
  const int rc1 =
      std::system((bin + " lsp < " + in.string() + " > " + out.string() + " 2>/dev/null").c_str());
  const std::string o1 = read(out);
  EXPECT_NE(o1.find("\"capabilities\""), std::string::npos) << o1;
  EXPECT_NE(o1.find("-32700"), std::string::npos) << o1;
  EXPECT_EQ(WEXITSTATUS(rc1), 1);  // the input ended without shutdown
  const int rc2 =
      std::system((bin + " lsp < " + in2.string() + " > " + out.string() + " 2>/dev/null").c_str());
  EXPECT_EQ(WEXITSTATUS(rc2), 0);
  EXPECT_NE(read(out).find("\"id\":2"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace itasc::lsp
