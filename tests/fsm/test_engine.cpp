// The step semantics (rFSM's), each as a small chart with its expected trace.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>

#include "alloc_counter.hpp"
#include "fsm_fixture.hpp"

namespace itasc::fsm {
namespace {

using testing::FsmTest;
using testing::Recorder;
using Strings = std::vector<std::string>;

const char* const kHello = R"(
return rfsm.state {
  hello = rfsm.state{ entry = function() trace("hello") end },
  world = rfsm.state{ entry = function() trace("world") end },
  rfsm.transition{ src = 'initial', tgt = 'hello' },
  rfsm.transition{ src = 'hello', tgt = 'world', events = {'e_done'} },
  rfsm.transition{ src = 'world', tgt = 'hello', events = {'e_restart'} },
}
)";

TEST_F(FsmTest, HelloWorldEntersHelloThenCompletesToWorld) {
  auto c = load("hello.lua", kHello, {{"e_restart"}});
  ASSERT_NE(c, nullptr) << diag_lines();
  EXPECT_TRUE(diags.empty()) << diag_lines();
  EXPECT_FALSE(c->started());
  EXPECT_EQ(c->active_leaf_fqn(), "");

  StepResult r = c->step();
  EXPECT_EQ(r.status, StepStatus::Busy);
  EXPECT_EQ(r.steps, 1);
  EXPECT_EQ(c->active_leaf_fqn(), "root.hello");
  EXPECT_EQ(trace, Strings{"hello"});
  ASSERT_EQ(c->queued_events().size(), 1u);
  EXPECT_EQ(c->model().event_name(c->queued_events()[0]), "e_done@root.hello");

  r = c->step();
  EXPECT_EQ(c->active_leaf_fqn(), "root.world");
  EXPECT_EQ(trace, (Strings{"hello", "world"}));
  EXPECT_EQ(c->active_fqns(), (Strings{"root", "root.world"}));

  r = c->run();  // e_done@root.world enables nothing
  EXPECT_EQ(r.status, StepStatus::Idle);
  EXPECT_EQ(r.transitions, 0);
  EXPECT_TRUE(c->idle());

  c->send_event("e_restart");
  r = c->run();
  EXPECT_EQ(r.status, StepStatus::Idle);
  EXPECT_EQ(r.transitions, 2);
  EXPECT_EQ(trace, (Strings{"hello", "world", "hello", "world"}));
  EXPECT_EQ(c->active_leaf_fqn(), "root.world");
}

TEST_F(FsmTest, IdleStepDoesNothing) {
  auto c = load("hello.lua", kHello);
  ASSERT_NE(c, nullptr) << diag_lines();
  (void)c->run();
  trace.clear();
  for (int i = 0; i < 3; ++i) {
    const StepResult r = c->step();
    EXPECT_EQ(r.status, StepStatus::Idle);
    EXPECT_EQ(r.steps, 0);
  }
  EXPECT_TRUE(trace.empty());
}

}  // namespace
}  // namespace itasc::fsm

namespace itasc::fsm {
namespace {

using testing::FsmTest;
using testing::Recorder;
using Strings = std::vector<std::string>;

// Actions trace "entry x" / "exit x"; the C++ observer sees the same order.
const char* const kNested = R"(
local function st(name, t)
  t = t or {}
  t.entry = function() trace('entry ' .. name) end
  t.exit = function() trace('exit ' .. name) end
  return rfsm.state(t)
end
return rfsm.state {
  outer = st('outer', {
    inner = st('inner', {
      leaf = st('leaf'),
      rfsm.transition{ src = 'initial', tgt = 'leaf' },
    }),
    rfsm.transition{ src = 'initial', tgt = 'inner' },
  }),
  other = st('other'),
  rfsm.transition{ src = 'initial', tgt = 'outer' },
  rfsm.transition{ src = 'outer', tgt = 'other', events = {'e_leave'},
                   effect = function() trace('effect leave') end },
  rfsm.transition{ src = 'other', tgt = 'root.outer.inner.leaf', events = {'e_deep'},
                   effect = function() trace('effect deep') end },
}
)";

TEST_F(FsmTest, NestedCompositesEnterOuterFirstAndExitInnermostFirst) {
  auto c = load("nested.lua", kNested, {{"e_leave", "e_deep"}});
  ASSERT_NE(c, nullptr) << diag_lines();
  Recorder rec;
  c->add_observer(&rec);
  (void)c->run();
  EXPECT_EQ(trace, (Strings{"entry outer", "entry inner", "entry leaf"}));
  EXPECT_EQ(c->active_fqns(),
            (Strings{"root", "root.outer", "root.outer.inner", "root.outer.inner.leaf"}));
  EXPECT_TRUE(c->is_active("root.outer.inner"));
  EXPECT_FALSE(c->is_active("root.other"));

  trace.clear();
  rec.log.clear();
  c->send_event("e_leave");
  EXPECT_EQ(c->run().transitions, 1);
  EXPECT_EQ(trace, (Strings{"exit leaf", "exit inner", "exit outer", "effect leave", "entry other"}));
  EXPECT_EQ(rec.log, (Strings{"exit root.outer.inner.leaf", "exit root.outer.inner", "exit root.outer",
                              "enter root.other"}));
  EXPECT_EQ(c->active_fqns(), (Strings{"root", "root.other"}));

  // An absolute target deep inside: every state on the way is entered, no initial is used.
  trace.clear();
  c->send_event("e_deep");
  (void)c->run();
  EXPECT_EQ(trace, (Strings{"exit other", "effect deep", "entry outer", "entry inner", "entry leaf"}));
  EXPECT_EQ(c->active_leaf_fqn(), "root.outer.inner.leaf");
}

TEST_F(FsmTest, OuterTransitionsWinOverInnerOnes) {
  auto c = load("outer.lua", R"(
return rfsm.state {
  a = rfsm.state {
    a1 = rfsm.state{}, a2 = rfsm.state{},
    rfsm.transition{ src = 'initial', tgt = 'a1' },
    rfsm.transition{ src = 'a1', tgt = 'a2', events = {'e_go'}, pn = 100 },
  },
  x = rfsm.state{},
  rfsm.transition{ src = 'initial', tgt = 'a' },
  rfsm.transition{ src = 'a', tgt = 'x', events = {'e_go'} },
}
)", {{"e_go"}});
  ASSERT_NE(c, nullptr) << diag_lines();
  (void)c->run();
  EXPECT_EQ(c->active_leaf_fqn(), "root.a.a1");
  c->send_event("e_go");
  (void)c->run();
  EXPECT_EQ(c->active_leaf_fqn(), "root.x");
}

TEST_F(FsmTest, HigherPnWinsWhateverTheOrder) {
  auto c = load("pn.lua", R"(
return rfsm.state {
  a = rfsm.state{}, low = rfsm.state{}, high = rfsm.state{},
  rfsm.transition{ src = 'initial', tgt = 'a' },
  rfsm.transition{ src = 'a', tgt = 'low', events = {'e_go'}, pn = 1 },
  rfsm.transition{ src = 'a', tgt = 'high', events = {'e_go'}, pn = 5 },
}
)", {{"e_go"}});
  ASSERT_NE(c, nullptr) << diag_lines();
  (void)c->run();
  c->send_event("e_go");
  (void)c->run();
  EXPECT_EQ(c->active_leaf_fqn(), "root.high");
}

TEST_F(FsmTest, AnyOneListedEventEnablesATransition) {
  auto c = load("any.lua", R"(
return rfsm.state {
  a = rfsm.state{}, b = rfsm.state{},
  rfsm.transition{ src = 'initial', tgt = 'a' },
  rfsm.transition{ src = 'a', tgt = 'b', events = {'e_one', 'e_two'} },
  rfsm.transition{ src = 'b', tgt = 'a', events = {'e_one', 'e_two'} },
}
)", {{"e_one", "e_two"}});
  ASSERT_NE(c, nullptr) << diag_lines();
  (void)c->run();
  c->send_event("e_two");
  (void)c->run();
  EXPECT_EQ(c->active_leaf_fqn(), "root.b");
  c->send_event("e_one");
  (void)c->run();
  EXPECT_EQ(c->active_leaf_fqn(), "root.a");
  c->send_event("e_three");  // unknown: enables nothing
  (void)c->run();
  EXPECT_EQ(c->active_leaf_fqn(), "root.a");
}

TEST_F(FsmTest, GuardsDecideAndSeeTheEvents) {
  auto c = load("guard.lua", R"(
allow = false
return rfsm.state {
  a = rfsm.state{}, guarded = rfsm.state{}, fallback = rfsm.state{}, silent = rfsm.state{},
  rfsm.transition{ src = 'initial', tgt = 'a' },
  rfsm.transition{ src = 'a', tgt = 'guarded', events = {'e_go'}, pn = 2,
                   guard = function(tr, events) trace('guard ' .. table.concat(events, ',')); return allow end },
  rfsm.transition{ src = 'a', tgt = 'fallback', events = {'e_go'}, pn = 1,
                   guard = function() return allow == false end },
  rfsm.transition{ src = 'fallback', tgt = 'a', events = {'e_back'} },
  -- rFSM: only `false` disables, a guard that returns nothing lets it pass
  rfsm.transition{ src = 'guarded', tgt = 'silent', events = {'e_go'}, guard = function() end },
}
)", {{"e_go", "e_back"}});
  ASSERT_NE(c, nullptr) << diag_lines();
  (void)c->run();
  c->send_event("e_go");
  (void)c->run();
  EXPECT_EQ(c->active_leaf_fqn(), "root.fallback");
  EXPECT_EQ(trace, Strings{"guard e_go"});
  c->send_event("e_back");
  (void)c->run();
  // flip the global from the host side
  c->send_event("e_go");
  Diagnostics d;
  ASSERT_EQ(host_->sandbox().run_file(write("allow.lua", "allow = true\n"), 0, d), dsl::RunStatus::Ok);
  (void)c->run();
  EXPECT_EQ(c->active_leaf_fqn(), "root.guarded");
  c->send_event("e_go");
  (void)c->run();
  EXPECT_EQ(c->active_leaf_fqn(), "root.silent");
}

TEST_F(FsmTest, CompoundTransitionsThroughConnectors) {
  auto c = load("conn.lua", R"(
speed = 0
return rfsm.state {
  idle = rfsm.state{ exit = function() trace('exit idle') end },
  slow = rfsm.state{ entry = function() trace('entry slow') end },
  fast = rfsm.state{ entry = function() trace('entry fast') end },
  choose = rfsm.connector{},
  rfsm.transition{ src = 'initial', tgt = 'idle' },
  rfsm.transition{ src = 'idle', tgt = 'choose', events = {'e_move'},
                   effect = function() trace('effect to choose') end },
  rfsm.transition{ src = 'choose', tgt = 'fast', guard = function() return speed > 10 end,
                   effect = function() trace('effect to fast') end },
  rfsm.transition{ src = 'choose', tgt = 'slow', guard = function() return speed > 0 and speed <= 10 end,
                   effect = function() trace('effect to slow') end },
  rfsm.transition{ src = 'fast', tgt = 'idle', events = {'e_stop'} },
}
)", {{"e_move", "e_stop"}});
  ASSERT_NE(c, nullptr) << diag_lines();
  (void)c->run();
  // speed 0: no way through the connector, so the whole transition is not enabled
  c->send_event("e_move");
  StepResult r = c->run();
  EXPECT_EQ(r.transitions, 0);
  EXPECT_EQ(c->active_leaf_fqn(), "root.idle");
  EXPECT_TRUE(trace.empty());

  Diagnostics d;
  ASSERT_EQ(host_->sandbox().run_file(write("speed.lua", "speed = 20\n"), 0, d), dsl::RunStatus::Ok);
  c->send_event("e_move");
  r = c->run();
  EXPECT_EQ(r.transitions, 1);
  EXPECT_EQ(c->active_leaf_fqn(), "root.fast");
  EXPECT_EQ(trace, (Strings{"exit idle", "effect to choose", "effect to fast", "entry fast"}));
}

TEST_F(FsmTest, DooIsResumedWhenIdleAndCompletes) {
  auto c = load("doo.lua", R"(
return rfsm.state {
  work = rfsm.state{ doo = function(fsm, state)
    for i = 1, 3 do trace('doo ' .. i); rfsm.yield(true) end
  end },
  done = rfsm.state{ entry = function() trace('entry done') end },
  rfsm.transition{ src = 'initial', tgt = 'work' },
  rfsm.transition{ src = 'work', tgt = 'done', events = {'e_done'} },
}
)");
  ASSERT_NE(c, nullptr) << diag_lines();
  StepResult r = c->run();  // enter, then one doo run that yields idle
  EXPECT_EQ(r.status, StepStatus::Idle);
  EXPECT_EQ(trace, Strings{"doo 1"});
  EXPECT_FALSE(c->idle());  // the doo is pending
  (void)c->run();
  EXPECT_EQ(trace, (Strings{"doo 1", "doo 2"}));
  (void)c->run();
  (void)c->run();  // the doo returns: e_done@root.work
  EXPECT_EQ(trace, (Strings{"doo 1", "doo 2", "doo 3", "entry done"}));
  EXPECT_EQ(c->active_leaf_fqn(), "root.done");
  EXPECT_TRUE(c->idle());
}

TEST_F(FsmTest, DooThatYieldsBusyRunsWithinOneRunAndEventsPreemptIt) {
  auto c = load("doo2.lua", R"(
return rfsm.state {
  work = rfsm.state{ doo = function() for i = 1, 3 do trace('doo ' .. i); rfsm.yield() end end },
  spin = rfsm.state{ doo = function() while true do trace('spin'); rfsm.yield(true) end end },
  other = rfsm.state{},
  rfsm.transition{ src = 'initial', tgt = 'work' },
  rfsm.transition{ src = 'work', tgt = 'spin', events = {'e_done'} },
  rfsm.transition{ src = 'spin', tgt = 'other', events = {'e_leave'} },
}
)", {{"e_leave"}});
  ASSERT_NE(c, nullptr) << diag_lines();
  (void)c->run();  // yields without `true` are not idle: the doo runs to its end, then spin once
  EXPECT_EQ(trace, (Strings{"doo 1", "doo 2", "doo 3", "spin"}));
  c->send_event("e_leave");  // an event is handled before the doo is resumed again
  (void)c->run();
  EXPECT_EQ(trace, (Strings{"doo 1", "doo 2", "doo 3", "spin"}));
  EXPECT_EQ(c->active_leaf_fqn(), "root.other");
}

TEST_F(FsmTest, EventsRaisedDuringAStepWaitForTheNextStep) {
  auto c = load("queue.lua", R"(
return rfsm.state {
  a = rfsm.state{}, c = rfsm.state{},
  b = rfsm.state{ entry = function(fsm) rfsm.send_events(fsm, 'e_next') end },
  rfsm.transition{ src = 'initial', tgt = 'a' },
  rfsm.transition{ src = 'a', tgt = 'b', events = {'e_go'} },
  rfsm.transition{ src = 'b', tgt = 'c', events = {'e_next'} },
  rfsm.transition{ src = 'c', tgt = 'a', events = {'e_go'} },
}
)", {{"e_go"}});
  ASSERT_NE(c, nullptr) << diag_lines();
  (void)c->run();
  c->send_event("e_go");
  StepResult r = c->step(1);
  EXPECT_EQ(r.transitions, 1);
  EXPECT_EQ(c->active_leaf_fqn(), "root.b");
  Strings queued;
  for (EventId e : c->queued_events()) queued.push_back(c->model().event_name(e));
  EXPECT_EQ(queued, (Strings{"e_next", "e_done@root.b"}));
  (void)c->step(1);
  EXPECT_EQ(c->active_leaf_fqn(), "root.c");

  // A step takes every queued event but executes one transition; the rest are gone (rFSM).
  (void)c->run();
  c->send_events({"e_go", "e_go"});
  r = c->step(1);
  EXPECT_EQ(c->active_leaf_fqn(), "root.a");
  EXPECT_EQ(c->queued_events().size(), 1u);  // only e_done@root.a, raised by the step itself
}

TEST_F(FsmTest, HostFunctionsAndHooks) {
  std::vector<std::string> calls;
  host_->register_function("itasc.set_weight", [&](const HostCall& call) {
    if (call.args.size() != 2 || !std::holds_alternative<std::string_view>(call.args[0]) ||
        !std::holds_alternative<double>(call.args[1])) {
      return HostReply::fail("expects (task, weight)");
    }
    calls.push_back(std::string(std::get<std::string_view>(call.args[0])) + "=" +
                    std::to_string(std::get<double>(call.args[1])));
    return HostReply::ok(true);
  });
  auto c = load("host.lua", R"(
return rfsm.state {
  a = rfsm.state{ entry = function() ok = itasc.set_weight('reach', 0.5) end },
  b = rfsm.state{ entry = function() itasc.set_weight('reach') end },
  rfsm.transition{ src = 'initial', tgt = 'a' },
  rfsm.transition{ src = 'a', tgt = 'b', events = {'e_done'} },
}
)");
  ASSERT_NE(c, nullptr) << diag_lines();
  Strings hooks;
  c->on_enter([&](const Chart& ch, NodeId s) { hooks.push_back("+" + ch.model().nodes[s].fqn); });
  c->on_exit([&](const Chart& ch, NodeId s) { hooks.push_back("-" + ch.model().nodes[s].fqn); });
  const StepResult r = c->run();
  EXPECT_EQ(calls, Strings{"reach=0.500000"});
  EXPECT_EQ(hooks, (Strings{"+root", "+root.a", "-root.a", "+root.b"}));
  EXPECT_EQ(r.status, StepStatus::ActionFailed);
  ASSERT_EQ(c->diagnostics().size(), 1u);
  EXPECT_EQ(format_line(c->diagnostics().items()[0]),
            dir_ + "/host.lua:4: err@ root.b.entry: itasc.set_weight: expects (task, weight)");
  EXPECT_EQ(c->active_leaf_fqn(), "root.b");  // the step completed all the same
}

class FsmLimitTest : public FsmTest {
 protected:
  FsmLimitTest() {
    dsl::SandboxLimits l;
    l.max_instructions = 200'000;
    make_host(l);
  }
};

TEST_F(FsmLimitTest, AnActionThatErrorsOrLoopsForeverBecomesADiagnostic) {
  auto c = load("bad.lua", R"(
return rfsm.state {
  a = rfsm.state{ entry = function() error('boom') end },
  b = rfsm.state{ entry = function() while true do end end },
  d = rfsm.state{ doo = function() local x = 0; while true do x = x + 1 end end },
  rfsm.transition{ src = 'initial', tgt = 'a' },
  rfsm.transition{ src = 'a', tgt = 'b', events = {'e_done'} },
  rfsm.transition{ src = 'b', tgt = 'd', events = {'e_done'} },
}
)");
  ASSERT_NE(c, nullptr) << diag_lines();
  StepResult r = c->step(1);
  EXPECT_EQ(r.status, StepStatus::ActionFailed);
  EXPECT_EQ(c->active_leaf_fqn(), "root.a");
  r = c->step(1);
  EXPECT_EQ(r.status, StepStatus::ActionFailed);
  EXPECT_EQ(c->active_leaf_fqn(), "root.b");
  r = c->run();
  EXPECT_EQ(r.status, StepStatus::ActionFailed);
  EXPECT_EQ(c->active_leaf_fqn(), "root.d");
  const Diagnostics d = c->take_diagnostics();
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(format_line(d.items()[0]), dir_ + "/bad.lua:3: err@ root.a.entry: boom");
  EXPECT_EQ(d.items()[1].path, "root.b.entry");
  EXPECT_EQ(d.items()[1].message, "instruction limit of 200000 exceeded (an endless loop?)");
  EXPECT_EQ(d.items()[1].where.line, 4);
  EXPECT_EQ(format_line(d.items()[2]),
            dir_ +
                "/bad.lua:5: err@ root.d.doo: the doo did not yield: instruction limit of "
                "200000 exceeded (an endless loop?)");
  EXPECT_TRUE(c->idle());  // a failed doo is over
  EXPECT_TRUE(c->take_diagnostics().empty());
}

TEST_F(FsmTest, IdleStepsAndLeafTransitionsWithoutActionsAllocateNothing) {
  auto c = load("loop.lua", R"(return rfsm.state {
  a = rfsm.state{}, b = rfsm.state{},
  rfsm.transition{ src = 'initial', tgt = 'a' },
  rfsm.transition{ src = 'a', tgt = 'b', events = {'e_go'} },
  rfsm.transition{ src = 'b', tgt = 'a', events = {'e_go'} },
}
)", {{"e_go"}});
  ASSERT_NE(c, nullptr) << diag_lines();
  (void)c->run();
  const EventId go = c->model().find_event("e_go");
  itasc::testing::AllocationCounter counter;
  for (int i = 0; i < 1000; ++i) {
    EXPECT_EQ(c->step().status, StepStatus::Idle);
  }
  for (int i = 0; i < 100; ++i) {
    c->send_event(i % 2 == 0 ? go : kNoEvent);
    c->send_event("e_go");  // by name: a known event is looked up without allocating
    (void)c->run();
  }
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_EQ(c->active_leaf_fqn(), "root.a");
}

// What the engine's control loop relies on in a cycle with events: entry and exit actions calling
// a host function with names longer than a string's inline buffer, a guard and an effect reading
// the events table (one event name longer than Lua's short strings), and events the chart's file
// does not name but the host made known (know_events). After one pass through the actions,
// nothing allocates; the guard and the effect see exactly the events of their step.
TEST_F(FsmTest, ActionsGuardsEffectsAndHostCallsWithKnownEventsAllocateNothing) {
  std::array<double, 4> numbers{};  // the last numbers the host function was given
  std::size_t calls = 0, long_names = 0;
  host_->register_function("itasc.set_weight", [&](const HostCall& call) {
    if (call.args.size() == 2) {
      const auto* s = std::get_if<std::string_view>(&call.args[0]);
      if (s != nullptr && s->size() > 20) ++long_names;
      if (const auto* d = std::get_if<double>(&call.args[1])) numbers[calls % numbers.size()] = *d;
    }
    ++calls;
    return HostReply::ok();
  });
  auto c = load("events.lua", R"(return rfsm.state {
  a = rfsm.state{ entry = function() itasc.set_weight('a_task_whose_name_is_long', 1) end },
  b = rfsm.state{ exit = function() itasc.set_weight('another_task_with_a_long_name', 2) end },
  rfsm.transition{ src = 'initial', tgt = 'a' },
  rfsm.transition{ src = 'a', tgt = 'b', events = {'e_go_with_a_name_longer_than_forty_characters'},
                   guard = function(t, events) return #events == 1 end },
  rfsm.transition{ src = 'b', tgt = 'a', events = {'e_back'},
                   effect = function(fsm, t, kind, events)
                     itasc.set_weight('the_effect_of_the_way_back', 10 * #events) end },
}
)",
                {{"e_go_with_a_name_longer_than_forty_characters", "e_back"}});
  ASSERT_NE(c, nullptr) << diag_lines();
  const std::vector<std::string> broadcast{"e_sent_to_every_chart_by_the_host_bus", "e_short"};
  c->know_events(broadcast);
  (void)c->run();  // enters a
  std::array<int, 3> transitions{};
  auto round = [&] {
    c->send_event("e_sent_to_every_chart_by_the_host_bus");
    c->send_event("e_short");
    c->send_event("e_go_with_a_name_longer_than_forty_characters");
    transitions[0] += c->run().transitions;  // three events: the guard wants one
    c->send_event("e_go_with_a_name_longer_than_forty_characters");
    transitions[1] += c->run().transitions;  // a -> b
    c->send_event("e_back");
    c->send_event("e_short");
    transitions[2] += c->run().transitions;  // b -> a: exit, effect (two events), entry
  };
  // Once through the guard, the effect and both actions: Lua's call stack grows to their depth
  // on the first call (once; it shrinks only in a garbage collection, which needs allocations).
  // The host's names are not sent yet: without know_events the first round would intern them.
  c->send_event("e_go_with_a_name_longer_than_forty_characters");
  (void)c->run();
  c->send_event("e_back");
  (void)c->run();
  ASSERT_EQ(c->active_leaf_fqn(), "root.a");
  std::size_t allocations = 0;
  {
    itasc::testing::AllocationCounter counter;
    for (int i = 0; i < 50; ++i) round();
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(transitions, (std::array<int, 3>{0, 50, 50}));
  EXPECT_EQ(calls, 1u + 3u * 51u);  // entering a, then exit, effect and entry in each pass
  EXPECT_EQ(long_names, calls);
  EXPECT_NE(std::find(numbers.begin(), numbers.end(), 20.0), numbers.end());  // two events
  EXPECT_EQ(c->active_leaf_fqn(), "root.a");
  EXPECT_TRUE(c->take_diagnostics().empty());
}

TEST_F(FsmTest, StateReferencesLocalRelativeAndAbsolute) {
  auto c = load("refs.lua", R"(return rfsm.state {
  initial = rfsm.connector{},  -- declared, not created
  ops = rfsm.state {
    a = rfsm.state{},
    deep = rfsm.state{ x = rfsm.state{}, y = rfsm.state{},
                       rfsm.transition{ src = 'initial', tgt = 'x' } },
    rfsm.transition{ src = 'initial', tgt = 'a' },
    rfsm.transition{ src = 'a', tgt = '.deep.y', events = {'e_rel'} },      -- relative
    rfsm.transition{ src = '.deep.y', tgt = 'root.parked', events = {'e_abs'} },  -- absolute
  },
  parked = rfsm.state{},
  rfsm.transition{ src = 'initial', tgt = 'ops' },
  rfsm.transition{ src = 'parked', tgt = 'ops.deep', events = {'e_back'} },  -- absolute without root
}
)", {{"e_rel", "e_abs", "e_back"}});
  ASSERT_NE(c, nullptr) << diag_lines();
  EXPECT_TRUE(diags.empty()) << diag_lines();
  EXPECT_FALSE(c->model().nodes[static_cast<std::size_t>(c->model().find("root.initial"))].implicit);
  EXPECT_TRUE(c->model().nodes[static_cast<std::size_t>(c->model().find("root.ops.initial"))].implicit);
  (void)c->run();
  EXPECT_EQ(c->active_leaf_fqn(), "root.ops.a");
  c->send_event("e_rel");
  (void)c->run();
  EXPECT_EQ(c->active_leaf_fqn(), "root.ops.deep.y");
  c->send_event("e_abs");
  (void)c->run();
  EXPECT_EQ(c->active_leaf_fqn(), "root.parked");
  c->send_event("e_back");
  (void)c->run();
  EXPECT_EQ(c->active_leaf_fqn(), "root.ops.deep.x");  // a composite target enters its initial
  // Every node knows where it was written.
  const Node& y = c->model().nodes[static_cast<std::size_t>(c->model().find("root.ops.deep.y"))];
  EXPECT_EQ(y.where.line, 5);
  EXPECT_EQ(c->model().transitions[2].where.line, 8);
}

}  // namespace
}  // namespace itasc::fsm
