// A scripted LSP client against the real `itasc lsp` over its stdin and stdout (lsp_client.hpp):
// initialize, diagnostics from unsaved buffers with the exact texts and ranges of `itasc check`,
// completion, hover, definition, symbols, and hostile input that must not end or hang the server.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "lsp_client.hpp"
#include "support.hpp"

namespace itasc::lsp {
namespace {

using nlohmann::json;
using std::chrono::milliseconds;
namespace fs = std::filesystem;

// Generous for a loaded machine and a sanitizer build: a check of the drawer takes well under a
// second; what a timeout catches is a server that hangs.
constexpr milliseconds kReply{30'000};

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The 0-based line and column of the first `needle` in `text`.
std::pair<int, int> find_position(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  if (at == std::string::npos) return {-1, -1};
  const int line = static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
  const std::size_t bol = text.rfind('\n', at);
  return {line, static_cast<int>(bol == std::string::npos ? at : at - bol - 1)};
}

// The drawer example copied to a fresh folder (the test's own files), and `itasc lsp` started
// and initialized on it.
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
    client_ = std::make_unique<testing::LspClient>(itasc::testing::itasc_binary(),
                                                   (dir_ / "lsp.stderr").string());
    const auto init = client_->request("initialize",
                                       {{"processId", ::getpid()},
                                        {"rootUri", "file://" + dir_.string()},
                                        {"capabilities", json::object()}},
                                       kReply);
    ASSERT_FALSE(init.empty()) << "no reply to initialize";
    const json& caps = init.back()["result"]["capabilities"];
    EXPECT_EQ(caps["hoverProvider"], true);
    EXPECT_EQ(caps["definitionProvider"], true);
    EXPECT_TRUE(caps.contains("completionProvider"));
    client_->notify("initialized", json::object(), kReply);
  }
  void TearDown() override {
    client_.reset();
    fs::remove_all(dir_);
  }

  std::string uri(const std::string& file) const { return "file://" + (dir_ / file).string(); }
  std::vector<json> open(const std::string& file, const std::string& text) {
    return client_->notify(
        "textDocument/didOpen",
        {{"textDocument",
          {{"uri", uri(file)}, {"languageId", "lua"}, {"version", 1}, {"text", text}}}},
        kReply);
  }
  std::vector<json> change(const std::string& file, const std::string& text, int version) {
    return client_->notify("textDocument/didChange",
                           {{"textDocument", {{"uri", uri(file)}, {"version", version}}},
                            {"contentChanges", {{{"text", text}}}}},
                           kReply);
  }
  // The reply's result to a request at a position of `file`.
  json at(const std::string& method, const std::string& file, std::pair<int, int> pos) {
    const auto out =
        client_->request(method,
                         {{"textDocument", {{"uri", uri(file)}}},
                          {"position", {{"line", pos.first}, {"character", pos.second}}}},
                         kReply);
    if (out.empty()) {
      ADD_FAILURE() << "no reply to " << method;
      return {};
    }
    return out.back()["result"];
  }
  // The last diagnostics published for `file` among `out`; null when none were.
  json diagnostics_for(const std::vector<json>& out, const std::string& file) const {
    json found;
    for (const json& m : out) {
      if (m.value("method", "") == "textDocument/publishDiagnostics" &&
          m["params"]["uri"] == uri(file)) {
        found = m["params"]["diagnostics"];
      }
    }
    return found;
  }
  static std::vector<std::string> labels(const json& result) {
    std::vector<std::string> v;
    for (const json& i : result) v.push_back(i["label"]);
    return v;
  }
  static bool has(const std::vector<std::string>& v, const std::string& x) {
    return std::find(v.begin(), v.end(), x) != v.end();
  }
  // The server still answers (after something hostile).
  void expect_alive() {
    const auto out = client_->request("textDocument/documentSymbol",
                                      {{"textDocument", {{"uri", uri("tasks.lua")}}}}, kReply);
    ASSERT_FALSE(out.empty()) << "the server stopped answering";
    EXPECT_TRUE(out.back()["result"].is_array()) << out.back().dump();
  }

  fs::path dir_;
  std::unique_ptr<testing::LspClient> client_;
};

TEST_F(Lsp, OpeningTheDrawerModelPublishesEmptyDiagnostics) {
  const auto out = open("app.lua", read(dir_ / "app.lua"));
  const json d = diagnostics_for(out, "app.lua");
  ASSERT_TRUE(d.is_array()) << "no publishDiagnostics for the opened file";
  EXPECT_TRUE(d.empty()) << d.dump(2);
}

// The case: a field misspelt in the unsaved buffer of an included file gets `itasc
// check`'s message, help and the whole key underlined; fixing the buffer clears it.
TEST_F(Lsp, AMisspelledFieldInTheUnsavedBufferIsUnderlinedAndFixingItClearsIt) {
  open("app.lua", read(dir_ / "app.lua"));
  const std::string saved = read(dir_ / "tasks.lua");
  open("tasks.lua", saved);
  std::string tasks = saved;
  const std::string from = "    name = \"pull_drawer_handle\"";
  const std::size_t at = tasks.find(from);
  ASSERT_NE(at, std::string::npos);
  tasks.replace(at, from.size(), "    ame = \"pull_drawer_handle\"");
  const json d = diagnostics_for(change("tasks.lua", tasks, 2), "tasks.lua");
  ASSERT_TRUE(d.is_array());
  // `itasc check`'s two errors, in its order: the misspelt key, then the name it lacks.
  ASSERT_EQ(d.size(), 2u) << d.dump(2);
  EXPECT_EQ(d[0]["message"],
            "err@ app.itasc.tasks[1].ame: illegal field 'ame' in sealed dict (value: "
            "pull_drawer_handle)\nhelp: did you mean 'name'?");
  EXPECT_EQ(d[0]["severity"], 1);
  EXPECT_EQ(d[0]["source"], "itasc");
  // Line 7 of tasks.lua, the whole key `ame` (columns 4 to 7).
  EXPECT_EQ(d[0]["range"], json({{"start", {{"line", 6}, {"character", 4}}},
                                 {"end", {{"line", 6}, {"character", 7}}}}));
  EXPECT_EQ(d[1]["message"], "err@ app.itasc.tasks[1]: non-optional field 'name' missing");
  // Line 6, the constructor `Task` whose table lacks it.
  EXPECT_EQ(d[1]["range"], json({{"start", {{"line", 5}, {"character", 2}}},
                                 {"end", {{"line", 5}, {"character", 6}}}}));
  // The message is `itasc check`'s on the same edit saved to disk.
  {
    const fs::path copy = dir_.string() + "_saved";
    fs::remove_all(copy);
    fs::copy(dir_, copy, fs::copy_options::recursive);
    std::ofstream(copy / "tasks.lua") << tasks;
    const std::string out = (copy / "check.out").string();
    std::system((itasc::testing::itasc_binary() + " check " + (copy / "app.lua").string() + " > " +
                 out + " 2>&1")
                    .c_str());
    const std::string printed = read(out);
    EXPECT_NE(printed.find("err@ app.itasc.tasks[1].ame: illegal field 'ame' in sealed dict "
                           "(value: pull_drawer_handle)"),
              std::string::npos)
        << printed;
    EXPECT_NE(printed.find("help: did you mean 'name'?"), std::string::npos) << printed;
    EXPECT_NE(printed.find("tasks.lua:6: err@ app.itasc.tasks[1]: non-optional field 'name' "
                           "missing"),
              std::string::npos)
        << printed;
    fs::remove_all(copy);
  }
  // The disk file was not touched.
  EXPECT_EQ(read(dir_ / "tasks.lua"), saved);
  const json cleared = diagnostics_for(change("tasks.lua", saved, 3), "tasks.lua");
  ASSERT_TRUE(cleared.is_array()) << "no publishDiagnostics after the fix";
  EXPECT_TRUE(cleared.empty()) << cleared.dump(2);
}

TEST_F(Lsp, AnErrorInTheOpenedFileIsPublishedOnOpen) {
  std::string app = read(dir_ / "app.lua");
  // A priority that is no whole number, straight from didOpen.
  std::string itasc = read(dir_ / "itasc.lua");
  const auto [line, col] = find_position(itasc, "priority = 2");
  ASSERT_GE(line, 0);
  itasc.replace(itasc.find("priority = 2"), 12, "priority = 2.5");
  open("app.lua", app);
  const json d = diagnostics_for(open("itasc.lua", itasc), "itasc.lua");
  ASSERT_TRUE(d.is_array());
  ASSERT_EQ(d.size(), 1u) << d.dump(2);
  const std::string message = d[0]["message"];
  EXPECT_EQ(message.rfind("err@ app.itasc.task_settings[", 0), 0u) << message;
  EXPECT_NE(message.find("priority"), std::string::npos) << message;
  EXPECT_EQ(d[0]["range"]["start"]["line"], line) << d.dump(2);
}

TEST_F(Lsp, CompletionOffersATasksFieldsTypesChainPrimitivesAndTheFramesOfARobot) {
  open("app.lua", read(dir_ / "app.lua"));
  const std::string tasks = read(dir_ / "tasks.lua");
  open("tasks.lua", tasks);
  // Inside `Task{`, at the start of line 7.
  const auto fields = labels(at("textDocument/completion", "tasks.lua", {6, 4}));
  for (const char* f : {"name", "vkc", "cc", "fsm", "uri", "dsl_version"}) {
    EXPECT_TRUE(has(fields, f)) << f;
  }
  EXPECT_FALSE(has(fields, "priority"));  // a TaskSetting's, not a Task's
  // After `type= "` of the VKC: VKC types, no CC types.
  auto [tl, tc] = find_position(tasks, "type= \"iTaSC::VKC_sixDof\"");
  const auto types = labels(at("textDocument/completion", "tasks.lua", {tl, tc + 7}));
  EXPECT_TRUE(has(types, "iTaSC::VKC_sixDof"));
  EXPECT_FALSE(has(types, "iTaSC::CC_sixDof_pff"));
  // Inside `chain={"`: the primitives.
  auto [cl, cc] = find_position(tasks, "{chain={\"TransZ\"");
  const auto prims = labels(at("textDocument/completion", "tasks.lua", {cl, cc + 9}));
  EXPECT_EQ(prims,
            (std::vector<std::string>{"TransX", "TransY", "TransZ", "RotX", "RotY", "RotZ"}));

  // After `"pr2.` in o2: the links of the PR2's URDF, from the last model that checked clean
  // (this very edit breaks it).
  std::string itasc = read(dir_ / "itasc.lua");
  const std::string gripper = "\"pr2.r_gripper_tool_frame\"";
  const std::size_t g = itasc.find(gripper);
  ASSERT_NE(g, std::string::npos);
  itasc.replace(g, gripper.size(), "\"pr2.");
  open("itasc.lua", itasc);
  auto [fl, fc] = find_position(itasc, "\"pr2.");
  const auto frames = labels(at("textDocument/completion", "itasc.lua", {fl, fc + 5}));
  EXPECT_TRUE(has(frames, "pr2.r_gripper_tool_frame"));
  EXPECT_TRUE(has(frames, "pr2.l_gripper_tool_frame"));
  EXPECT_TRUE(has(frames, "pr2.base_link"));
}

TEST_F(Lsp, HoverExplainsAFieldAComponentTypeAndAFrame) {
  open("app.lua", read(dir_ / "app.lua"));
  const std::string itasc = read(dir_ / "itasc.lua");
  open("itasc.lua", itasc);
  auto [pl, pc] = find_position(itasc, "priority");
  ASSERT_GE(pl, 0);
  const json h = at("textDocument/hover", "itasc.lua", {pl, pc + 2});
  const std::string md = h["contents"]["value"];
  EXPECT_NE(md.find("**TaskSetting.priority**"), std::string::npos) << md;
  EXPECT_NE(md.find("1 the most important"), std::string::npos) << md;
  EXPECT_EQ(h["range"], json({{"start", {{"line", pl}, {"character", pc}}},
                              {"end", {{"line", pl}, {"character", pc + 8}}}}));

  auto [fl, fc] = find_position(itasc, "pr2.r_gripper_tool_frame");
  ASSERT_GE(fl, 0);
  const std::string frame =
      at("textDocument/hover", "itasc.lua", {fl, fc + 6})["contents"]["value"];
  EXPECT_NE(frame.find("**pr2.r_gripper_tool_frame**"), std::string::npos) << frame;
  EXPECT_NE(frame.find("parent link `r_gripper_palm_link`"), std::string::npos) << frame;

  const std::string tasks = read(dir_ / "tasks.lua");
  open("tasks.lua", tasks);
  auto [tl, tc] = find_position(tasks, "iTaSC::CC_sixDof_pff");
  const std::string type = at("textDocument/hover", "tasks.lua", {tl, tc + 3})["contents"]["value"];
  EXPECT_NE(type.find("**iTaSC::CC_sixDof_pff**"), std::string::npos) << type;
  EXPECT_NE(type.find("| `Kp` |"), std::string::npos) << type;
}

TEST_F(Lsp, DefinitionFindsATaskAFileAndAStatechartState) {
  open("app.lua", read(dir_ / "app.lua"));
  const std::string itasc = read(dir_ / "itasc.lua");
  open("itasc.lua", itasc);
  auto [tl, tc] = find_position(itasc, "task = \"pull_drawer_handle\"");
  ASSERT_GE(tl, 0);
  const json d = at("textDocument/definition", "itasc.lua", {tl, tc + 11});
  EXPECT_EQ(d["uri"], uri("tasks.lua"));
  // `name = "pull_drawer_handle"` on line 7 of tasks.lua: the name itself.
  EXPECT_EQ(d["range"], json({{"start", {{"line", 6}, {"character", 12}}},
                              {"end", {{"line", 6}, {"character", 30}}}}));

  const std::string app = read(dir_ / "app.lua");
  auto [al, ac] = find_position(app, "file://app_supervisor.lua");
  ASSERT_GE(al, 0);
  EXPECT_EQ(at("textDocument/definition", "app.lua", {al, ac + 9})["uri"],
            uri("app_supervisor.lua"));

  // A transition's target: the state of that name in the statechart.
  const std::string chart = read(dir_ / "itasc_supervisor.lua");
  open("itasc_supervisor.lua", chart);
  auto [gl, gc] = find_position(chart, "tgt = 'grasping'");
  ASSERT_GE(gl, 0);
  const json s = at("textDocument/definition", "itasc_supervisor.lua", {gl, gc + 9});
  ASSERT_TRUE(s.is_object()) << s.dump();
  EXPECT_EQ(s["uri"], uri("itasc_supervisor.lua"));
  auto [dl, dc] = find_position(chart, "grasping = rfsm.state");
  EXPECT_EQ(s["range"], json({{"start", {{"line", dl}, {"character", dc}}},
                              {"end", {{"line", dl}, {"character", dc + 8}}}}));
}

TEST_F(Lsp, DocumentSymbolsAreTheFilesEntities) {
  open("tasks.lua", read(dir_ / "tasks.lua"));
  const auto out = client_->request("textDocument/documentSymbol",
                                    {{"textDocument", {{"uri", uri("tasks.lua")}}}}, kReply);
  ASSERT_FALSE(out.empty());
  std::vector<std::string> names;
  for (const json& s : out.back()["result"]) names.push_back(s["name"]);
  EXPECT_EQ(names, (std::vector<std::string>{"pull_drawer_handle", "open_drawer",
                                             "avoid_joint_limits", "keep_joint_config"}));
}

// In a .cpf the properties of the type the model configures with it: CC_sixDof_pff.cpf is the
// config of the two iTaSC::CC_sixDof_pff controllers, so no JointLimitAvoidance `margin`, no
// CC_PDFJoints `Kd`. Inside `name="` the name alone; on a fresh line the whole element.
TEST_F(Lsp, CompletionAndHoverInAPropertyFileAreThoseOfTheTypeItConfigures) {
  open("app.lua", read(dir_ / "app.lua"));
  std::string cpf = read(dir_ / "CC_sixDof_pff.cpf");
  const std::string end = "</properties>";
  cpf.replace(cpf.find(end), end.size(), "  <simple name=\"\n" + end);
  open("CC_sixDof_pff.cpf", cpf);
  auto [nl, nc] = find_position(cpf, "<simple name=\"\n");
  const json in_name = at("textDocument/completion", "CC_sixDof_pff.cpf", {nl, nc + 14});
  const auto names = labels(in_name);
  for (const char* p : {"Kp", "W", "position_tolerance", "orientation_tolerance"}) {
    EXPECT_TRUE(has(names, p)) << p;
  }
  EXPECT_FALSE(has(names, "margin"));
  EXPECT_FALSE(has(names, "Kd"));
  EXPECT_FALSE(has(names, "chain"));
  for (const json& i : in_name) EXPECT_FALSE(i.contains("insertText")) << i.dump();

  const json fresh = at("textDocument/completion", "CC_sixDof_pff.cpf", {nl + 1, 0});
  json tolerance;
  for (const json& i : fresh) {
    if (i["label"] == "position_tolerance") tolerance = i;
  }
  ASSERT_TRUE(tolerance.is_object()) << fresh.dump();
  EXPECT_EQ(tolerance["detail"], "iTaSC::CC_sixDof_pff: double, default 0.001, 0 .. inf");
  EXPECT_EQ(tolerance["insertText"],
            "<simple name=\"position_tolerance\" type=\"double\"><value>0.001</value></simple>");

  auto [hl, hc] = find_position(cpf, "\"position_tolerance\"");
  const std::string md =
      at("textDocument/hover", "CC_sixDof_pff.cpf", {hl, hc + 3})["contents"]["value"];
  EXPECT_EQ(md.rfind("**position_tolerance** of `iTaSC::CC_sixDof_pff`: double, default 0.001", 0),
            0u)
      << md;
}

// A statechart or property file no application uses gets the checks it allows on its own, from
// the unsaved buffer; fixing it clears them.
TEST_F(Lsp, ALoneStatechartAndPropertyFileGetTheirOwnDiagnostics) {
  fs::create_directories(dir_ / "lone");
  const std::string chart =
      "return rfsm.state{\n"
      "  a = rfsm.state{},\n"
      "  rfsm.transition{src = 'initial', tgt = 'a'},\n"
      "  rfsm.transition{src = 'a', tgt = 'b', events = {'e_x'}},\n"
      "}\n";
  std::ofstream(dir_ / "lone/chart.lua") << chart;
  json d = diagnostics_for(open("lone/chart.lua", chart), "lone/chart.lua");
  ASSERT_TRUE(d.is_array());
  ASSERT_EQ(d.size(), 1u) << d.dump(2);
  EXPECT_EQ(d[0]["message"],
            "err@ root[2].tgt: unknown target state 'b': no state 'b' in root\nhelp: did you mean "
            "'a'?");
  EXPECT_EQ(d[0]["range"]["start"]["line"], 3);
  std::string fixed = chart;
  fixed.replace(fixed.find("tgt = 'b'"), 9, "tgt = 'a'");
  d = diagnostics_for(change("lone/chart.lua", fixed, 2), "lone/chart.lua");
  ASSERT_TRUE(d.is_array());
  EXPECT_TRUE(d.empty()) << d.dump(2);

  const std::string cpf =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<properties>\n"
      "  <simple name=\"Kp\" type=\"double\"><value>abc</value></simple>\n</properties>\n";
  std::ofstream(dir_ / "lone/gains.cpf") << cpf;
  d = diagnostics_for(open("lone/gains.cpf", cpf), "lone/gains.cpf");
  ASSERT_TRUE(d.is_array());
  ASSERT_EQ(d.size(), 1u) << d.dump(2);
  EXPECT_EQ(d[0]["message"], "err@ gains.cpf.Kp: value 'abc' of property 'Kp' is not a double");
  EXPECT_EQ(d[0]["range"]["start"]["line"], 2);
  // Half-typed XML: the parser's line.
  d = diagnostics_for(change("lone/gains.cpf", cpf.substr(0, cpf.size() - 14), 2),
                      "lone/gains.cpf");
  ASSERT_EQ(d.size(), 1u) << d.dump(2);
  EXPECT_EQ(d[0]["message"].get<std::string>().rfind("err@ gains.cpf: malformed property file", 0),
            0u)
      << d.dump(2);
}

// Hostile buffers: a half-typed file, a loop, a memory bomb, a huge buffer. Each is answered with
// a diagnostic in bounded time, and the server goes on answering.
TEST_F(Lsp, HostileBuffersEndInADiagnosticAndTheServerStaysUp) {
  open("app.lua", read(dir_ / "app.lua"));
  const json syntax = diagnostics_for(
      change("app.lua", "return Application {\n  name = \"x\",\n  itasc = \n", 2), "app.lua");
  ASSERT_TRUE(syntax.is_array());
  ASSERT_EQ(syntax.size(), 1u) << syntax.dump(2);
  EXPECT_EQ(syntax[0]["message"].get<std::string>().rfind("err@ app: syntax error: ", 0), 0u)
      << syntax.dump(2);

  auto timed = [&](const std::string& text, int version) {
    const auto t0 = std::chrono::steady_clock::now();
    const json d = diagnostics_for(change("app.lua", text, version), "app.lua");
    const auto spent = std::chrono::steady_clock::now() - t0;
    // The sandbox's limits (instructions, 2 s of CPU, memory), not the test's timeout, end it.
    EXPECT_LT(spent, std::chrono::seconds(15));
    return d;
  };
  json d = timed("while true do end\nreturn Application{}\n", 3);
  ASSERT_EQ(d.size(), 1u) << d.dump(2);
  EXPECT_EQ(d[0]["message"].get<std::string>().rfind(
                "err@ app: instruction limit of 10000000 exceeded (an endless loop?)", 0),
            0u)
      << d.dump(2);
  EXPECT_EQ(d[0]["range"]["start"]["line"], 0);

  d = timed("local s = 'x'\nwhile true do s = s .. s end\n", 4);
  ASSERT_EQ(d.size(), 1u) << d.dump(2);
  EXPECT_NE(d[0]["message"].get<std::string>().find("memory limit"), std::string::npos)
      << d.dump(2);
  EXPECT_EQ(d[0]["range"]["start"]["line"], 1);

  d = timed("local t = {}\nsetmetatable(t, {__gc = function() while true do end end})\n", 5);
  ASSERT_EQ(d.size(), 1u) << d.dump(2);
  EXPECT_NE(d[0]["message"].get<std::string>().find("finalizers (__gc) are not available"),
            std::string::npos)
      << d.dump(2);

  // A buffer larger than any model file may be (the file-size cap applies to buffers too).
  d = timed("-- " + std::string(std::size_t{17} << 20, 'x') + "\n", 6);
  ASSERT_EQ(d.size(), 1u) << d.dump(2);
  EXPECT_NE(d[0]["message"].get<std::string>().find("is larger than"), std::string::npos)
      << d.dump(2);
  expect_alive();
}

// A buffer is read under the rules of a file: it reaches no file outside the model's folder,
// however it names it (an include, a file:// of a statechart).
TEST_F(Lsp, ABufferReachesNoFileOutsideTheModelsFolder) {
  const fs::path canary = dir_.string() + "_canary.lua";
  std::ofstream(canary) << "secret = 1\n";
  const std::string outside = "../" + canary.filename().string();
  std::string app = read(dir_ / "app.lua");
  const std::string include = "include \"itasc.lua\"";
  app.replace(app.find(include), include.size(), include + "\ninclude \"" + outside + "\"");
  const json d = diagnostics_for(open("app.lua", app), "app.lua");
  ASSERT_TRUE(d.is_array());
  ASSERT_EQ(d.size(), 1u) << d.dump(2);
  EXPECT_EQ(d[0]["message"],
            "err@ app: include of '" + outside + "' outside the model's folder is not allowed");
  EXPECT_EQ(d[0]["range"]["start"]["line"], 7);

  app = read(dir_ / "app.lua");
  app.replace(app.find("file://app_supervisor.lua"), 25, "file://" + outside);
  const json f = diagnostics_for(change("app.lua", app, 2), "app.lua");
  ASSERT_TRUE(f.is_array());
  ASSERT_EQ(f.size(), 1u) << f.dump(2);
  EXPECT_EQ(f[0]["message"],
            "err@ app.fsm.fsm: file 'file://" + outside +
                "' is outside the model's folder\nhelp: a model reads files only inside its own "
                "folder (and the shipped robots/ and fsm/ folders); copy the file next to the "
                "model");
  fs::remove(canary);
}

TEST_F(Lsp, MalformedJsonRpcIsAnsweredAndTheServerStaysUp) {
  // Not JSON.
  client_->send_raw("Content-Length: 9\r\n\r\n{not json");
  auto m = client_->next(kReply);
  ASSERT_TRUE(m);
  EXPECT_EQ((*m)["error"]["code"], -32700);
  // Not an object; a request without a method; an unknown method; parameters of the wrong type.
  client_->send(json::array({1, 2}));
  m = client_->next(kReply);
  ASSERT_TRUE(m);
  EXPECT_EQ((*m)["error"]["code"], -32600);
  client_->send({{"jsonrpc", "2.0"}, {"id", 7}});
  m = client_->next(kReply);
  ASSERT_TRUE(m);
  EXPECT_EQ((*m)["id"], 7);
  EXPECT_EQ((*m)["error"]["code"], -32600);
  auto r = client_->request("no/such", json::object(), kReply);
  ASSERT_FALSE(r.empty());
  EXPECT_EQ(r.back()["error"]["code"], -32601);
  r = client_->request("textDocument/hover", 3, kReply);
  ASSERT_FALSE(r.empty());
  EXPECT_EQ(r.back()["error"]["code"], -32603);
  // A garbage header: reported to the client's log, and skipped.
  client_->send_raw("Content-Length: nonsense\r\n\r\n");
  m = client_->next(kReply);
  ASSERT_TRUE(m);
  EXPECT_EQ((*m)["method"], "window/logMessage");
  EXPECT_EQ((*m)["params"]["message"], "bad Content-Length header: Content-Length: nonsense");
  // A message over the limit of 64 MiB: reported, its bytes read and dropped (never held), and
  // the message after it is read as usual.
  const std::size_t big = (std::size_t{64} << 20) + 1;
  client_->send_raw("Content-Length: " + std::to_string(big) + "\r\n\r\n");
  m = client_->next(kReply);
  ASSERT_TRUE(m);
  EXPECT_EQ((*m)["params"]["message"], "a message of " + std::to_string(big) +
                                           " bytes is larger than the limit of 67108864 and is "
                                           "skipped");
  client_->send_raw(std::string(big, 'x'));
  expect_alive();
}

TEST(LspBinary, ShutdownThenExitEndsWithStatusZeroAndEndOfInputWithOne) {
  const fs::path dir = fs::temp_directory_path() / ("itasc_lsp_bin_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  {
    testing::LspClient c(itasc::testing::itasc_binary(), (dir / "stderr").string());
    ASSERT_FALSE(c.request("initialize", {{"capabilities", json::object()}}, kReply).empty());
    const auto s = c.request("shutdown", nullptr, kReply);
    ASSERT_FALSE(s.empty());
    EXPECT_TRUE(s.back()["result"].is_null());
    c.send({{"jsonrpc", "2.0"}, {"method", "exit"}});
    EXPECT_EQ(c.finish(kReply), 0);
  }
  {
    testing::LspClient c(itasc::testing::itasc_binary(), (dir / "stderr").string());
    // Before initialize, a request is refused (and the server stays up).
    const auto early = c.request("textDocument/hover", json::object(), kReply);
    ASSERT_FALSE(early.empty());
    EXPECT_EQ(early.back()["error"]["code"], -32002);
    EXPECT_EQ(c.finish(kReply), 1);  // the input ended without shutdown
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace itasc::lsp
