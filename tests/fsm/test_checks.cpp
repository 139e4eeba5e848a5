// Model checks of FSM files, with their exact diagnostics; the lifecycle library across three
// levels; `itasc fsm`.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>

#include "fsm_fixture.hpp"
#include "itasc/core/source.hpp"
#include "itasc/fsm/model_check.hpp"

namespace itasc::fsm {
namespace {

using testing::FsmTest;
using Strings = std::vector<std::string>;

TEST_F(FsmTest, UnknownTargetSaysWhereAndSuggests) {
  auto c = load("typo.lua", R"(return rfsm.state {
  hello = rfsm.state{},
  world = rfsm.state{},
  rfsm.transition{ src = 'initial', tgt = 'hello' },
  rfsm.transition{ src = 'hello', tgt = 'wrold', events = {'e_done'} },
}
)");
  EXPECT_EQ(c, nullptr);
  ASSERT_EQ(diags.size(), 1u) << diag_lines();
  EXPECT_EQ(format_line(diags.items()[0]),
            dir_ + "/typo.lua:5: err@ root[2].tgt: unknown target state 'wrold': no state 'wrold' in root");
  EXPECT_EQ(diags.items()[0].help, "did you mean 'world'?");
}

TEST_F(FsmTest, UnknownSourceAndPathsThatMissALevel) {
  auto c = load("src.lua", R"(return rfsm.state {
  outer = rfsm.state{
    leaf = rfsm.state{},
    rfsm.transition{ src = 'initial', tgt = 'leaf' },
    rfsm.transition{ src = 'leaf', tgt = '.nested.deep', events = {'e_x'} },
  },
  hello = rfsm.state{},
  rfsm.transition{ src = 'initial', tgt = 'hello' },
  rfsm.transition{ src = 'helo', tgt = 'outer', events = {'e_x'} },
  rfsm.transition{ src = 'hello', tgt = 'leaf', events = {'e_y'} },
}
)");
  EXPECT_EQ(c, nullptr);
  EXPECT_EQ(diag_lines(),
            dir_ + "/src.lua:9: err@ root[2].src: unknown source state 'helo': no state 'helo' in root\n" +
            dir_ + "/src.lua:5: err@ root.outer[2].tgt: unknown target state '.nested.deep': no state 'nested' in root.outer\n" +
            dir_ + "/src.lua:10: err@ root[3].tgt: unknown target state 'leaf': no state 'leaf' in root\n");
  ASSERT_EQ(diags.size(), 3u);
  EXPECT_EQ(diags.items()[0].help, "did you mean 'hello'?");
  EXPECT_EQ(diags.items()[2].help, "there is a 'leaf' at root.outer.leaf; write it as 'root.outer.leaf'");
}

TEST_F(FsmTest, DooOnACompositeState) {
  auto c = load("doo.lua", R"(return rfsm.state {
  busy = rfsm.state{
    doo = function() end,
    a = rfsm.state{},
    rfsm.transition{ src = 'initial', tgt = 'a' },
  },
  rfsm.transition{ src = 'initial', tgt = 'busy' },
}
)");
  EXPECT_EQ(c, nullptr);
  ASSERT_EQ(diags.size(), 1u) << diag_lines();
  EXPECT_EQ(format_line(diags.items()[0]),
            dir_ + "/doo.lua:2: err@ root.busy: 'doo' is not allowed in a composite state "
                   "(root.busy has sub-states: a)");
  EXPECT_EQ(diags.items()[0].help, "move the doo into a leaf state inside it");
}

TEST_F(FsmTest, MissingInitialConnectors) {
  auto c = load("noinit.lua", R"(return rfsm.state {
  idle = rfsm.state{},
  running = rfsm.state{
    a = rfsm.state{},
    b = rfsm.state{},
  },
  rfsm.transition{ src = 'idle', tgt = 'running', events = {'e_go'} },
}
)");
  EXPECT_EQ(c, nullptr);
  EXPECT_EQ(diag_lines(),
            dir_ + "/noinit.lua:1: err@ root: the root state has no 'initial' connector: nothing says "
                   "where the chart starts\n" +
            dir_ + "/noinit.lua:3: err@ root.running: composite state has no 'initial' connector, but "
                   "the transition at " + dir_ + "/noinit.lua:7 enters it\n");
  ASSERT_EQ(diags.size(), 2u);
  EXPECT_EQ(diags.items()[0].help, "add rfsm.transition{src='initial', tgt='idle'}");
  EXPECT_EQ(diags.items()[1].help,
            "add rfsm.transition{src='initial', tgt='a'} inside root.running, or target one of its "
            "sub-states");
}

TEST_F(FsmTest, UnreachableStatesAreWarnings) {
  auto c = load("unreach.lua", R"(return rfsm.state {
  a = rfsm.state{},
  b = rfsm.state{},
  island = rfsm.state{
    x = rfsm.state{},
    rfsm.transition{ src = 'initial', tgt = 'x' },
  },
  rfsm.transition{ src = 'initial', tgt = 'a' },
  rfsm.transition{ src = 'a', tgt = 'b', events = {'e_done'} },
}
)");
  ASSERT_NE(c, nullptr) << diag_lines();
  ASSERT_EQ(diags.size(), 1u) << diag_lines();  // not again for island.x
  EXPECT_EQ(format_line(diags.items()[0]),
            dir_ + "/unreach.lua:4: warn@ root.island: unreachable state: no transition leads to it or into it");
  EXPECT_EQ(diags.items()[0].severity, Severity::Warning);
}

TEST_F(FsmTest, EventsNothingRaisesAreWarnings) {
  auto c = load("events.lua", R"(return rfsm.state {
  idle = rfsm.state{ entry = function(fsm) rfsm.send_events(fsm, 'e_tick') end },
  moving = rfsm.state{},
  done = rfsm.state{},
  comp = rfsm.state{ x = rfsm.state{}, rfsm.transition{ src = 'initial', tgt = 'x' } },
  rfsm.transition{ src = 'initial', tgt = 'idle' },
  rfsm.transition{ src = 'idle', tgt = 'moving', events = {'e_tick'} },
  rfsm.transition{ src = 'moving', tgt = 'done', events = {'e_strat', 'e_done'} },
  rfsm.transition{ src = 'done', tgt = 'comp', events = {'e_go'} },
  rfsm.transition{ src = 'comp', tgt = 'idle', events = {'e_done'} },
}
)",
                {{"e_start", "e_go"}});
  ASSERT_NE(c, nullptr) << diag_lines();
  EXPECT_EQ(diag_lines(),
            dir_ + "/events.lua:8: warn@ root[3].events: event 'e_strat' of transition root.moving -> "
                   "root.done is never raised: no action sends it, it is no completion event, and the "
                   "host does not declare it\n" +
            dir_ + "/events.lua:10: warn@ root[5].events: event 'e_done@root.comp' of transition "
                   "root.comp -> root.idle is never raised: no action sends it, it is no completion "
                   "event, and the host does not declare it\n");
  ASSERT_EQ(diags.size(), 2u);
  EXPECT_EQ(diags.items()[0].help, "did you mean 'e_start'?");
  EXPECT_EQ(diags.items()[1].help,
            "only leaf states complete: root.comp is composite and never raises e_done; use a "
            "sub-state's completion");
}

TEST_F(FsmTest, HostDeclaredEventsCountAsRaised) {
  host_->declare_event("e_strat");
  auto c = load("declared.lua", R"(return rfsm.state {
  a = rfsm.state{}, b = rfsm.state{},
  rfsm.transition{ src = 'initial', tgt = 'a' },
  rfsm.transition{ src = 'a', tgt = 'b', events = {'e_strat'} },
}
)");
  ASSERT_NE(c, nullptr);
  EXPECT_TRUE(diags.empty()) << diag_lines();
}

TEST_F(FsmTest, ConflictingTransitions) {
  auto c = load("conflict.lua", R"(return rfsm.state {
  a = rfsm.state{}, b = rfsm.state{}, c = rfsm.state{},
  rfsm.transition{ src = 'initial', tgt = 'a' },
  rfsm.transition{ src = 'a', tgt = 'b', events = {'e_go', 'e_x'} },
  rfsm.transition{ src = 'a', tgt = 'c', events = {'e_go'} },
  rfsm.transition{ src = 'b', tgt = 'a', events = {'e_go'}, pn = 1 },
  rfsm.transition{ src = 'b', tgt = 'c', events = {'e_go'} },
  rfsm.transition{ src = 'c', tgt = 'a', events = {'e_go'}, guard = function() return true end },
  rfsm.transition{ src = 'c', tgt = 'b', events = {'e_go'} },
}
)",
                {{"e_go", "e_x"}});
  EXPECT_EQ(c, nullptr);
  ASSERT_EQ(diags.size(), 1u) << diag_lines();
  EXPECT_EQ(format_line(diags.items()[0]),
            dir_ + "/conflict.lua:5: err@ root[3]: conflicting transitions from root.a on 'e_go' (pn 0, "
                   "no guard): to root.b (" + dir_ + "/conflict.lua:4) and to root.c (" + dir_ +
                   "/conflict.lua:5)");
  EXPECT_EQ(diags.items()[0].help, "give one a higher pn, or a guard");
}

TEST_F(FsmTest, FileMistakesThatAreNotAboutStates) {
  auto c = load("noroot.lua", "return { a = 1 }\n");
  EXPECT_EQ(c, nullptr);
  ASSERT_EQ(diags.size(), 1u);
  EXPECT_EQ(format_line(diags.items()[0]),
            dir_ +
                "/noroot.lua:1: err@ : an FSM file must return its root state, got a plain table "
                "(not made by rfsm.state)");

  diags = Diagnostics();
  c = load("fields.lua", R"(return rfsm.state {
  a = rfsm.state{ enrty = function() end }, b = rfsm.state{},
  rfsm.transition{ src = 'initial', tgt = 'a' },
  rfsm.transition{ src = 'a', tgt = 'b', event = {'e_done'} },
  rfsm.transition{ src = 'b', tgt = 'a', events = 'e_done' },
  42,
}
)");
  EXPECT_EQ(c, nullptr);
  EXPECT_EQ(diag_lines(),
            dir_ + "/fields.lua:1: err@ root[4]: illegal array entry #4: not a transition (got a number)\n" +
            dir_ + "/fields.lua:2: warn@ root.a.enrty: function 'enrty' is not an action of the state "
                   "and never runs\n" +
            dir_ + "/fields.lua:4: warn@ root[2].event: unknown field 'event' in a transition has no "
                   "meaning\n" +
            dir_ + "/fields.lua:5: err@ root[3].events: 'events' must be a table of strings, got a "
                   "string\n");
  ASSERT_EQ(diags.size(), 4u);
  EXPECT_EQ(diags.items()[0].help, "array entries of a state are rfsm.transition{...}");
  EXPECT_EQ(diags.items()[1].help, "did you mean 'entry'?");
  EXPECT_EQ(diags.items()[2].help, "did you mean 'events'?");
}

TEST_F(FsmTest, CheckFileCollectsEverything) {
  const std::string path = write("bad.lua", R"(return rfsm.state {
  a = rfsm.state{},
  rfsm.transition{ src = 'initial', tgt = 'b' },
}
)");
  Diagnostics d;
  EXPECT_FALSE(check_file(path, d));
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d.items()[0].message, "unknown target state 'b': no state 'b' in root");
  Diagnostics ok;
  EXPECT_TRUE(check_file("fsm/lifecycle_application.lua", ok));
  EXPECT_TRUE(ok.empty());
}

// The three levels of the paper, each a lifecycle from the shipped library, talking over a bus.
TEST_F(FsmTest, LevelLifecycleDrivenEndToEndByEvents) {
  write("app.lua", R"(return rfsm.library("lifecycle.lua").application{})");
  write("itasc.lua", R"(
local lifecycle = rfsm.library("lifecycle.lua")
return lifecycle.itasc{
  running = rfsm.state{
    reach = rfsm.state{ entry = function() itasc.enable_task('reach') end },
    grasp = rfsm.state{},
    rfsm.transition{ src = 'initial', tgt = 'reach' },
    rfsm.transition{ src = 'reach', tgt = 'grasp', events = {'e_reached'} },
  },
  entry = { stopped = function() trace('itasc stopped') end },
}
)");
  write("task.lua", R"(return rfsm.library("lifecycle.lua").task{})");
  EventBus bus;
  bus.install(*host_);
  Strings enabled;
  host_->register_function("itasc.enable_task", [&](const HostCall& call) {
    enabled.emplace_back(std::get<std::string_view>(call.args[0]));
    return HostReply::ok();
  });
  Strings delivered;
  bus.on_deliver = [&](std::string_view e, std::string_view to) {
    delivered.push_back(std::string(e) + "->" + std::string(to));
  };
  ChartLoadOptions opts;
  opts.external_events = {"e_reached"};
  auto app = host_->load(dir_ + "/app.lua", diags);
  auto it = host_->load(dir_ + "/itasc.lua", diags, opts);
  auto task = host_->load(dir_ + "/task.lua", diags);
  ASSERT_TRUE(app && it && task) << diag_lines();
  EXPECT_TRUE(diags.empty()) << diag_lines();
  bus.attach(*task, ChartLevel::Task, "reach");
  bus.attach(*it, ChartLevel::Itasc, "itasc");
  bus.attach(*app, ChartLevel::Application, "application");

  EXPECT_EQ(bus.run_all(), StepStatus::Idle);
  EXPECT_EQ(app->active_leaf_fqn(), "root.running");
  EXPECT_EQ(it->active_leaf_fqn(), "root.running.reach");
  EXPECT_EQ(task->active_leaf_fqn(), "root.running");
  EXPECT_EQ(enabled, Strings{"reach"});
  EXPECT_EQ(delivered,
            (Strings{"e_configITASC->itasc", "e_configTasks->reach", "e_ITASCConfigured->application",
                     "e_TaskConfigured->itasc", "e_startITASC->itasc", "e_startTasks->reach",
                     "e_ITASCStarted->application", "e_TaskStarted->itasc"}));

  it->send_event("e_reached");
  EXPECT_EQ(bus.run_all(), StepStatus::Idle);
  EXPECT_EQ(it->active_leaf_fqn(), "root.running.grasp");

  delivered.clear();
  app->send_event("e_stop");
  EXPECT_EQ(bus.run_all(), StepStatus::Idle);
  EXPECT_EQ(app->active_leaf_fqn(), "root.stopped");
  EXPECT_EQ(it->active_leaf_fqn(), "root.stopped");
  EXPECT_EQ(task->active_leaf_fqn(), "root.stopped");
  EXPECT_EQ(trace, Strings{"itasc stopped"});
  EXPECT_EQ(delivered, (Strings{"e_stopITASC->itasc", "e_stopTasks->reach", "e_ITASCStopped->application",
                                "e_TaskStopped->itasc"}));
}

TEST_F(FsmTest, EmergencyFromAnyLifecycleStatePropagatesDown) {
  write("app.lua", R"(return rfsm.library("lifecycle.lua").application{})");
  write("itasc.lua", R"(return rfsm.library("lifecycle.lua").itasc{})");
  EventBus bus;
  bus.install(*host_);
  auto app = host_->load(dir_ + "/app.lua", diags);
  auto it = host_->load(dir_ + "/itasc.lua", diags);
  ASSERT_TRUE(app && it) << diag_lines();
  bus.attach(*app, ChartLevel::Application, "application");
  bus.attach(*it, ChartLevel::Itasc, "itasc");
  // Stop half-way: the application waits in configuring until the iTaSC level answers.
  EXPECT_EQ(bus.start_all(), StepStatus::Idle);
  EXPECT_EQ(app->run().status, StepStatus::Idle);
  EXPECT_EQ(app->active_leaf_fqn(), "root.configuring");
  app->send_event("e_emergency");
  EXPECT_EQ(bus.run_all(), StepStatus::Idle);
  EXPECT_EQ(app->active_leaf_fqn(), "root.emergency");
  EXPECT_EQ(it->active_leaf_fqn(), "root.emergency");
}

TEST_F(FsmTest, RaisingToAnUnknownLevelIsAnError) {
  EventBus bus;
  bus.install(*host_);
  auto c = load("raise.lua", R"(return rfsm.state {
  a = rfsm.state{ entry = function() itasc.raise('e_x', 'itsac') end },
  rfsm.transition{ src = 'initial', tgt = 'a' },
}
)");
  ASSERT_NE(c, nullptr) << diag_lines();
  bus.attach(*c, ChartLevel::Application, "application");
  EXPECT_EQ(c->run().status, StepStatus::ActionFailed);
  ASSERT_EQ(c->diagnostics().size(), 1u);
  EXPECT_EQ(format_line(c->diagnostics().items()[0]),
            dir_ + "/raise.lua:2: err@ root.a.entry: itasc.raise: unknown target 'itsac' for event "
                   "'e_x' (known: application, itasc, tasks, all, self)");
}

// ---- `itasc fsm` ----

std::string run_cli(const std::string& args, int& rc) {
  const char* bin = std::getenv("ITASC_BINARY");
  if (bin == nullptr) return "";
  std::string out;
  FILE* p = popen((std::string(bin) + " " + args + " 2>&1").c_str(), "r");
  std::array<char, 512> buf{};
  while (fgets(buf.data(), buf.size(), p) != nullptr) out += buf.data();
  rc = WEXITSTATUS(pclose(p));
  return out;
}

TEST_F(FsmTest, CliPrintsEachStep) {
  if (std::getenv("ITASC_BINARY") == nullptr) GTEST_SKIP() << "ITASC_BINARY not set";
  const std::string path = write("hello.lua", R"(return rfsm.state {
  hello = rfsm.state{},
  world = rfsm.state{},
  rfsm.transition{ src = 'initial', tgt = 'hello' },
  rfsm.transition{ src = 'hello', tgt = 'world', events = {'e_done'} },
  rfsm.transition{ src = 'world', tgt = 'hello', events = {'e_restart'} },
}
)");
  int rc = -1;
  const std::string out = run_cli("fsm " + path + " --events e_restart", rc);
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(out,
            "step 1  events: e_init_fsm\n"
            "    enter root\n"
            "    trans root.initial -> root.hello  (" + path + ":4)\n"
            "    enter root.hello\n"
            "    raise e_done@root.hello\n"
            "    active: root > root.hello\n"
            "step 2  events: e_done@root.hello\n"
            "    exit  root.hello\n"
            "    trans root.hello -> root.world  (" + path + ":5)\n"
            "    enter root.world\n"
            "    raise e_done@root.world\n"
            "    active: root > root.world\n"
            "step 3  events: e_done@root.world\n"
            "    no enabled transition\n"
            "    active: root > root.world\n"
            "idle in root.world\n"
            "send e_restart\n"
            "step 4  events: e_restart\n"
            "    exit  root.world\n"
            "    trans root.world -> root.hello  (" + path + ":6)\n"
            "    enter root.hello\n"
            "    raise e_done@root.hello\n"
            "    active: root > root.hello\n"
            "step 5  events: e_done@root.hello\n"
            "    exit  root.hello\n"
            "    trans root.hello -> root.world  (" + path + ":5)\n"
            "    enter root.world\n"
            "    raise e_done@root.world\n"
            "    active: root > root.world\n"
            "step 6  events: e_done@root.world\n"
            "    no enabled transition\n"
            "    active: root > root.world\n"
            "idle in root.world\n");

  const std::string dot = run_cli("fsm " + path + " --dot --events e_restart", rc);
  EXPECT_EQ(rc, 0);
  EXPECT_NE(dot.find("\"root.hello\" -> \"root.world\" [label=\"e_done@root.hello\"];"),
            std::string::npos) << dot;
  EXPECT_EQ(dot.rfind("digraph", 0), 0u) << dot;

  const std::string bad = write("bad.lua", "return rfsm.state{ rfsm.transition{src='initial', tgt='x'} }\n");
  const std::string err = run_cli("fsm " + bad, rc);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(err.find(bad + ":1: err@ root[1].tgt: unknown target state 'x': no state 'x' in root"),
            std::string::npos) << err;
  run_cli("fsm", rc);
  EXPECT_EQ(rc, 2);
}

TEST_F(FsmTest, ItascCheckVerifiesTheStatechartsOfAModel) {
  if (std::getenv("ITASC_BINARY") == nullptr) GTEST_SKIP() << "ITASC_BINARY not set";
  // The paper's listings (tests/corpus/paper_listings), with a typo in the iTaSC-level statechart.
  const std::string model = dir_ + "/open_drawer";
  std::filesystem::copy("tests/corpus/paper_listings", model, std::filesystem::copy_options::recursive);
  int rc = -1;
  std::string out = run_cli("check " + model + "/app.lua", rc);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("0 errors, 0 warnings"), std::string::npos) << out;

  const std::string sup = model + "/itasc_supervisor.lua";
  std::string text = *read_file(sup);
  const std::size_t at = text.find("tgt = 'opening'");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 15, "tgt = 'openin'");
  std::ofstream(sup) << text;
  out = run_cli("check " + model + "/app.lua", rc);
  EXPECT_EQ(rc, 1) << out;
  EXPECT_NE(out.find(sup + ":10: err@ root.running[1].tgt: unknown target state 'openin': no state "
                           "'openin' in root.running\n"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("help: did you mean 'opening'?"), std::string::npos) << out;
}

TEST_F(FsmTest, CheckFilesCountsEventsRaisedByOtherLevels) {
  const std::string up = write("up.lua", R"(return rfsm.state {
  a = rfsm.state{ entry = function() itasc.raise('e_ping', 'itasc') end },
  rfsm.transition{ src = 'initial', tgt = 'a' },
}
)");
  const std::string down = write("down.lua", R"(return rfsm.state {
  a = rfsm.state{}, b = rfsm.state{},
  rfsm.transition{ src = 'initial', tgt = 'a' },
  rfsm.transition{ src = 'a', tgt = 'b', events = {'e_ping'} },
  rfsm.transition{ src = 'b', tgt = 'a', events = {'e_pong'} },
}
)");
  Diagnostics d;
  const std::vector<std::string> files{up, down, down};
  check_files(files, d);
  ASSERT_EQ(d.size(), 1u);  // e_ping is raised by up.lua; e_pong by nobody; down.lua once
  EXPECT_EQ(d.items()[0].message,
            "event 'e_pong' of transition root.b -> root.a is never raised: no action sends it, it "
            "is no completion event, and the host does not declare it");
}

TEST_F(FsmTest, BusRunAllResumesAnIdleDooOncePerCall) {
  EventBus bus;
  bus.install(*host_);
  auto worker = load("worker.lua", R"(return rfsm.state {
  work = rfsm.state{ doo = function()
    while true do trace('tick'); itasc.raise('e_tick', 'application'); rfsm.yield(true) end
  end },
  rfsm.transition{ src = 'initial', tgt = 'work' },
}
)");
  auto counter = load("counter.lua", R"(n = 0
return rfsm.state {
  count = rfsm.state{ entry = function() n = n + 1; trace('count ' .. n) end },
  rfsm.transition{ src = 'initial', tgt = 'count' },
  rfsm.transition{ src = 'count', tgt = 'count', events = {'e_tick'} },
}
)");
  ASSERT_TRUE(worker && counter) << diag_lines();
  bus.attach(*counter, ChartLevel::Application, "application");
  bus.attach(*worker, ChartLevel::Itasc, "itasc");
  EXPECT_EQ(bus.run_all(), StepStatus::Idle);
  EXPECT_EQ(trace, (Strings{"count 1", "tick", "count 2"}));
  trace.clear();
  EXPECT_EQ(bus.run_all(), StepStatus::Idle);
  EXPECT_EQ(trace, (Strings{"tick", "count 3"}));
}

TEST_F(FsmTest, AbsurdlyDeepNestingIsRefused) {
  auto c = load("deep.lua", R"(local s = rfsm.state{}
for i = 1, 200 do s = rfsm.state{ c = s, rfsm.transition{ src = 'initial', tgt = 'c' } } end
return rfsm.state{ top = s, rfsm.transition{ src = 'initial', tgt = 'top' } }
)");
  EXPECT_EQ(c, nullptr);
  ASSERT_FALSE(diags.empty());
  EXPECT_EQ(diags.items()[0].message, "states nested deeper than 48 levels");
}

}  // namespace
}  // namespace itasc::fsm
