// Hostile and broken statecharts (issue 20, statechart classes), each class with its own cases
// and the exact diagnostics: events raised without bound in one step, a long finite chain that
// is no endless loop, a doo that never yields, itasc.raise to a target nothing answers to,
// diagnostics without a line; and run_chart_text, the entry point of the statechart fuzzer.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "fsm_fixture.hpp"
#include "itasc/fsm/model_check.hpp"

namespace itasc::fsm {
namespace {

using testing::FsmTest;
using Strings = std::vector<std::string>;

std::string lines_of(const Diagnostics& d) {
  std::string out;
  for (const Diagnostic& x : d.items()) out += format_line(x) + "\n";
  return out;
}

// ---- events per step ------------------------------------------------------------------------

TEST_F(FsmTest, AnActionRaisingEventsInALoopFillsTheQueueAndIsNamed) {
  auto c = load("flood.lua", R"(return rfsm.state {
  a = rfsm.state{ entry = function(fsm)
    for i = 1, 100000 do rfsm.send_events(fsm, 'e_tick') end
  end },
  b = rfsm.state{},
  rfsm.transition{ src = 'initial', tgt = 'a' },
  rfsm.transition{ src = 'a', tgt = 'b', events = {'e_tick'} },
}
)");
  ASSERT_NE(c, nullptr) << diag_lines();
  const StepResult r = c->step(1);
  EXPECT_EQ(r.status, StepStatus::EventLimit);
  EXPECT_EQ(step_status_name(r.status), "event queue full");
  EXPECT_EQ(c->queued_events().size(), 256u);  // the queue's room, not 100000
  const Diagnostics d = c->take_diagnostics();
  ASSERT_EQ(d.size(), 1u) << lines_of(d);
  EXPECT_EQ(format_line(d.items()[0]),
            dir_ +
                "/flood.lua:2: err@ root.a.entry: the event queue of the chart is full (256 "
                "events) while in root.a: its action root.a.entry raised more events than one "
                "step can take; 'e_tick' and later ones are dropped");
  EXPECT_EQ(d.items()[0].help,
            "raise each event once (a loop around rfsm.send_events or itasc.raise?); the queue "
            "holds RunLimits::max_queued_events events");
  // The chart goes on: the queued events are taken by the next step.
  EXPECT_EQ(c->run().status, StepStatus::Idle);
  EXPECT_EQ(c->active_leaf_fqn(), "root.b");
}

TEST_F(FsmTest, TheHostFloodingAChartIsReportedAtTheActiveState) {
  auto c = load("host.lua", R"(return rfsm.state {
  a = rfsm.state{},
  rfsm.transition{ src = 'initial', tgt = 'a' },
  rfsm.transition{ src = 'a', tgt = 'a', events = {'e_x'} },
}
)",
                {{"e_x"}});
  ASSERT_NE(c, nullptr) << diag_lines();
  EXPECT_EQ(c->run().status, StepStatus::Idle);
  for (int i = 0; i < 300; ++i) c->send_event("e_x");
  EXPECT_EQ(c->queued_events().size(), 256u);
  const Diagnostics d = c->take_diagnostics();
  ASSERT_EQ(d.size(), 1u) << lines_of(d);
  EXPECT_EQ(format_line(d.items()[0]),
            dir_ +
                "/host.lua:2: err@ root.a: the event queue of the chart is full (256 events) "
                "while in root.a: the host raised more events than one step can take; 'e_x' "
                "and later ones are dropped");
}

TEST_F(FsmTest, EventNamesMadeUpAtRunTimeAreBounded) {
  auto c = load("names.lua", R"(return rfsm.state {
  a = rfsm.state{ entry = function(fsm)
    for i = 1, 100000 do rfsm.send_events(fsm, 'e_' .. i) end
  end },
  rfsm.transition{ src = 'initial', tgt = 'a' },
}
)");
  ASSERT_NE(c, nullptr) << diag_lines();
  const std::size_t known = c->model().events.size();
  EXPECT_EQ(c->step(1).status, StepStatus::EventLimit);
  EXPECT_EQ(c->model().events.size(), known + 256);
  const Diagnostics d = c->take_diagnostics();
  ASSERT_EQ(d.size(), 1u) << lines_of(d);
  EXPECT_EQ(format_line(d.items()[0]),
            dir_ +
                "/names.lua:2: err@ root.a.entry: more than 256 different event names that no "
                "transition of " +
                dir_ +
                "/names.lua uses were sent to the chart; 'e_257' and "
                "later ones are dropped");
}

// ---- a long chain is no endless loop --------------------------------------------------------

std::string chain(int n) {
  std::string s = "return rfsm.state {\n";
  for (int i = 1; i <= n; ++i) s += "  s" + std::to_string(i) + " = rfsm.state{},\n";
  s += "  rfsm.transition{ src = 'initial', tgt = 's1' },\n";
  for (int i = 1; i < n; ++i) {
    s += "  rfsm.transition{ src = 's" + std::to_string(i) + "', tgt = 's" + std::to_string(i + 1) +
         "', events = {'e_done'} },\n";
  }
  return s + "}\n";
}

TEST_F(FsmTest, ALongFiniteChainIsNotCalledAnEndlessLoop) {
  auto c = load("chain.lua", chain(60));
  ASSERT_NE(c, nullptr) << diag_lines();
  c->run_limits().max_steps = 50;
  EXPECT_EQ(c->run().status, StepStatus::StepLimit);
  const Diagnostics d = c->take_diagnostics();
  ASSERT_EQ(d.size(), 1u) << lines_of(d);
  EXPECT_EQ(format_line(d.items()[0]),
            dir_ +
                "/chain.lua:51: err@ root.s50: run() stopped after 50 steps in a chain of "
                "transitions that never entered a state twice: not an endless loop, but longer "
                "than the limit of 50 steps per run; root.s50 is where it stopped");
  EXPECT_EQ(d.items()[0].help,
            "a chart this long needs a higher step limit (RunLimits::max_steps); or let the chain "
            "wait for an event between its parts");
  // And it is finite: the next run ends it.
  EXPECT_EQ(c->run().status, StepStatus::Idle);
  EXPECT_EQ(c->active_leaf_fqn(), "root.s60");
}

TEST_F(FsmTest, ACycleOfCompletionsIsAnEndlessLoop) {
  auto c = load("cycle.lua", R"(return rfsm.state {
  a = rfsm.state{},
  b = rfsm.state{},
  rfsm.transition{ src = 'initial', tgt = 'a' },
  rfsm.transition{ src = 'a', tgt = 'b', events = {'e_done'} },
  rfsm.transition{ src = 'b', tgt = 'a', events = {'e_done'} },
}
)");
  ASSERT_NE(c, nullptr) << diag_lines();
  c->run_limits().max_steps = 50;
  EXPECT_EQ(c->run().status, StepStatus::StepLimit);
  const Diagnostics d = c->take_diagnostics();
  ASSERT_EQ(d.size(), 1u) << lines_of(d);
  // 50 steps: entering (a), then 49 transitions; the last one entered b.
  EXPECT_EQ(format_line(d.items()[0]),
            dir_ +
                "/cycle.lua:3: err@ root.b: run() stopped after 50 steps: an endless loop: "
                "root.a was entered again within the same run (transitions keep raising events "
                "for each other)");
  EXPECT_EQ(d.items()[0].help,
            "a transition back into root.a needs an event that is not raised on every pass, or a "
            "guard");
}

// ---- a doo that never yields ----------------------------------------------------------------

class FsmBudgetTest : public FsmTest {
 protected:
  FsmBudgetTest() {
    dsl::SandboxLimits l;
    l.max_instructions = 100'000;
    make_host(l);
  }
};

TEST_F(FsmBudgetTest, ADooThatNeverYieldsIsReportedAtItsLoop) {
  auto c = load("spin.lua", R"(return rfsm.state {
  spin = rfsm.state{ doo = function()
    local x = 0
    while true do x = x + 1 end
  end },
  rfsm.transition{ src = 'initial', tgt = 'spin' },
}
)");
  ASSERT_NE(c, nullptr) << diag_lines();
  EXPECT_EQ(c->run().status, StepStatus::ActionFailed);
  const Diagnostics d = c->take_diagnostics();
  ASSERT_EQ(d.size(), 1u) << lines_of(d);
  EXPECT_EQ(format_line(d.items()[0]),
            dir_ +
                "/spin.lua:4: err@ root.spin.doo: the doo did not yield: instruction limit of "
                "100000 exceeded (an endless loop?)");
  EXPECT_EQ(d.items()[0].help,
            "a doo runs as a coroutine until it yields: call rfsm.yield() inside its loops "
            "(rfsm.yield(true) while it has nothing to do), so that the chart can step");
  EXPECT_TRUE(c->idle());  // the failed doo is over; the chart is not stuck
}

TEST_F(FsmBudgetTest, ADooThatYieldedBeforeAndThenSpinsIsReportedAtTheSpin) {
  auto c = load("late.lua", R"(return rfsm.state {
  work = rfsm.state{ doo = function()
    rfsm.yield()
    rfsm.yield()
    local helper = function() while true do end end
    helper()
  end },
  rfsm.transition{ src = 'initial', tgt = 'work' },
}
)");
  ASSERT_NE(c, nullptr) << diag_lines();
  EXPECT_EQ(c->run().status, StepStatus::ActionFailed);
  const Diagnostics d = c->take_diagnostics();
  ASSERT_EQ(d.size(), 1u) << lines_of(d);
  EXPECT_EQ(format_line(d.items()[0]),
            dir_ +
                "/late.lua:5: err@ root.work.doo: the doo did not yield: instruction limit of "
                "100000 exceeded (an endless loop?)");
}

// ---- itasc.raise to an unknown target, found by the check -----------------------------------

TEST_F(FsmTest, TheCheckFindsRaisesToTargetsNothingAnswersTo) {
  const std::string app = write("app.lua", R"(return rfsm.state {
  a = rfsm.state{
    entry = function()
      itasc.raise('e_go', 'reech')
      itasc.raise('e_go', 'reach')
      itasc.raise('e_go', 'tasks')
      itasc.raise('e_go', 'self')
      itasc.raise('e_go', 'application')
    end,
    exit = function() itasc.raise('e_stop', 'itasc') end,
  },
  rfsm.transition{ src = 'initial', tgt = 'a' },
  rfsm.transition{ src = 'a', tgt = 'a', events = {'e_go'},
                   effect = function() itasc.raise("e_x", [[nobody]]) end },
}
)");
  const std::string task = write("task.lua", R"(return rfsm.state {
  idle = rfsm.state{}, moving = rfsm.state{},
  rfsm.transition{ src = 'initial', tgt = 'idle' },
  rfsm.transition{ src = 'idle', tgt = 'moving', events = {'e_go'} },
  rfsm.transition{ src = 'moving', tgt = 'idle', events = {'e_stop', 'e_x'} },
}
)");
  const std::vector<ChartFile> charts{{app, ChartLevel::Application, "application"},
                                      {task, ChartLevel::Task, "reach"}};
  Diagnostics d;
  check_charts(charts, d);
  ASSERT_EQ(d.size(), 3u) << lines_of(d);
  EXPECT_EQ(format_line(d.items()[0]),
            dir_ +
                "/app.lua:4: err@ root.a.entry: itasc.raise('e_go', ...) to unknown target "
                "'reech': no chart of the model is called so");
  EXPECT_EQ(d.items()[0].help, "did you mean 'reach'?");
  EXPECT_EQ(format_line(d.items()[1]),
            dir_ +
                "/app.lua:10: err@ root.a.exit: itasc.raise('e_stop', ...) to unknown target "
                "'itasc': the model has no statechart at the itasc level");
  EXPECT_EQ(format_line(d.items()[2]),
            dir_ +
                "/app.lua:14: err@ root[2].effect: itasc.raise('e_x', ...) to unknown target "
                "'nobody': no chart of the model is called so");
  EXPECT_EQ(d.items()[2].help, "targets: self, all, tasks, application, reach, task");
}

// ---- every diagnostic of a statechart file has a line ---------------------------------------

TEST_F(FsmTest, AFileThatReturnsNoStateIsReportedAtItsReturnOrItsEnd) {
  EXPECT_EQ(load("plain.lua", "local t = {}\nreturn t\n\n"), nullptr);
  EXPECT_EQ(load("none.lua", "local s = rfsm.state{}\n-- no return\n\n"), nullptr);
  EXPECT_EQ(diag_lines(),
            dir_ +
                "/plain.lua:2: err@ : an FSM file must return its root state, got a plain "
                "table (not made by rfsm.state)\n" +
                dir_ + "/none.lua:2: err@ : an FSM file must return its root state, got nil\n");
}

TEST_F(FsmTest, AnErrorWithoutAPositionIsPlacedAtItsAction) {
  auto c = load("table.lua", R"(return rfsm.state {
  a = rfsm.state{
    entry = function() error({code = 7}) end,
  },
  b = rfsm.state{},
  rfsm.transition{ src = 'initial', tgt = 'a' },
  rfsm.transition{ src = 'a', tgt = 'b', events = {'e_done'},
                   guard = function() error(setmetatable({}, {})) end },
}
)");
  ASSERT_NE(c, nullptr) << diag_lines();
  EXPECT_EQ(c->run().status, StepStatus::ActionFailed);
  const Diagnostics d = c->take_diagnostics();
  ASSERT_EQ(d.size(), 2u) << lines_of(d);
  // The message is the sandbox's; where it is, is the chart's: the action's first line.
  EXPECT_EQ(d.items()[0].path, "root.a.entry");
  EXPECT_EQ(d.items()[0].where.file, dir_ + "/table.lua");
  EXPECT_EQ(d.items()[0].where.line, 3);
  EXPECT_EQ(d.items()[1].path, "root[2].guard");
  EXPECT_EQ(d.items()[1].where.file, dir_ + "/table.lua");
  EXPECT_EQ(d.items()[1].where.line, 8);
}

// ---- run_chart_text, for the fuzzer ---------------------------------------------------------

TEST(FsmText, AChartFromTextLoadsAndSteps) {
  const Strings events{"e_go", "e_back", "e_go"};
  Diagnostics d;
  const ChartTextResult r = run_chart_text(R"(return rfsm.state {
  a = rfsm.state{}, b = rfsm.state{ entry = function() itasc.raise('e_seen') end },
  rfsm.transition{ src = 'initial', tgt = 'a' },
  rfsm.transition{ src = 'a', tgt = 'b', events = {'e_go'} },
  rfsm.transition{ src = 'b', tgt = 'a', events = {'e_back'} },
}
)",
                                           events, d);
  EXPECT_TRUE(r.loaded);
  EXPECT_EQ(r.status, StepStatus::Idle);
  EXPECT_EQ(r.active, (Strings{"root", "root.b"}));
  EXPECT_EQ(r.steps, 4);  // entering, then one transition per event (e_seen takes none)
  EXPECT_TRUE(d.empty()) << lines_of(d);
}

TEST(FsmText, BrokenTextIsADiagnosticNeverACrash) {
  const Strings none;
  struct Case {
    std::string text;
    std::string ending;  // of the first diagnostic's one-line form
  };
  const std::vector<Case> cases{
      {"return 42", "/chart.lua:1: err@ : an FSM file must return its root state, got number"},
      {std::string("\0\xff(", 3), ""},  // a syntax error: the sandbox's message
      {"return rfsm.state{ a = rfsm.state{}, rfsm.transition{ src = 'initial', tgt = 'x' } }",
       "/chart.lua:1: err@ root[1].tgt: unknown target state 'x': no state 'x' in root"},
  };
  for (const Case& c : cases) {
    Diagnostics d;
    const ChartTextResult r = run_chart_text(c.text, none, d);
    EXPECT_FALSE(r.loaded) << c.text;
    ASSERT_FALSE(d.empty()) << c.text;
    const std::string first = format_line(d.items()[0]);
    if (!c.ending.empty()) {
      ASSERT_GE(first.size(), c.ending.size());
      EXPECT_EQ(first.substr(first.size() - c.ending.size()), c.ending);
    }
    EXPECT_GT(d.items()[0].where.line, 0) << first;
  }
}

TEST(FsmText, AFloodingChartStopsAtTheQueue) {
  const Strings events{"e_go"};
  Diagnostics d;
  dsl::SandboxLimits limits;
  limits.max_instructions = 100'000;
  const ChartTextResult r = run_chart_text(R"(return rfsm.state {
  a = rfsm.state{},
  b = rfsm.state{ entry = function(fsm) while true do rfsm.send_events(fsm, 'e_go') end end },
  rfsm.transition{ src = 'initial', tgt = 'a' },
  rfsm.transition{ src = 'a', tgt = 'b', events = {'e_go'} },
}
)",
                                           events, d, limits);
  EXPECT_TRUE(r.loaded);
  EXPECT_EQ(r.status, StepStatus::EventLimit);
  ASSERT_FALSE(d.empty());
  EXPECT_EQ(d.items()[0].path, "root.b.entry");
  EXPECT_EQ(d.items()[0].where.line, 3);
}

}  // namespace
}  // namespace itasc::fsm
