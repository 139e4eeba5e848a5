// Name resolution of statecharts without Lua: models built by hand, as the table walker would
// leave them, resolved by detail::resolve_state / resolve_chart, with the exact diagnostics.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "itasc/fsm/chart.hpp"
#include "resolve.hpp"

namespace itasc::fsm {
namespace {

using detail::RawTransition;

// A chart under construction: nodes and transitions as the walker adds them (fqn, depth,
// children, source lines in "c.lua").
class ChartBuilder {
 public:
  ChartBuilder() {
    Node root;
    root.name = "root";
    root.fqn = "root";
    root.where = {"c.lua", 1, 0};
    model.nodes.push_back(root);
    model.intern_event("e_init_fsm");
  }

  NodeId state(NodeId parent, const std::string& name, int line) {
    return add(parent, name, NodeKind::State, line);
  }
  NodeId connector(NodeId parent, const std::string& name, int line) {
    const NodeId c = add(parent, name, NodeKind::Connector, line);
    if (name == "initial") model.nodes[static_cast<std::size_t>(parent)].initial = c;
    return c;
  }
  void transition(NodeId owner, const std::string& src, const std::string& tgt,
                  std::vector<std::string> events, int line, int pn = 0) {
    Transition t;
    t.owner = owner;
    t.pn = pn;
    t.where = {"c.lua", line, 0};
    const int index = ++array_entries_[owner];
    t.path = model.nodes[static_cast<std::size_t>(owner)].fqn + "[" + std::to_string(index) + "]";
    RawTransition r;
    r.id = static_cast<TransitionId>(model.transitions.size());
    r.owner = owner;
    r.src = src;
    r.tgt = tgt;
    r.events = std::move(events);
    model.transitions.push_back(std::move(t));
    raw.push_back(std::move(r));
  }

  std::string resolve() {
    detail::resolve_chart(model, raw, diags);
    std::string out;
    for (const Diagnostic& d : diags.items()) {
      out += format_line(d) + (d.help.empty() ? "" : " [help: " + d.help + "]") + "\n";
    }
    return out;
  }

  NodeId find(const std::string& fqn) const { return model.find(fqn); }

  ChartModel model;
  std::vector<RawTransition> raw;
  Diagnostics diags;

 private:
  NodeId add(NodeId parent, const std::string& name, NodeKind kind, int line) {
    const auto id = static_cast<NodeId>(model.nodes.size());
    Node n;
    n.name = name;
    n.kind = kind;
    n.parent = parent;
    n.fqn = model.nodes[static_cast<std::size_t>(parent)].fqn + "." + name;
    n.depth = model.nodes[static_cast<std::size_t>(parent)].depth + 1;
    n.where = {"c.lua", line, 0};
    model.nodes[static_cast<std::size_t>(parent)].children.push_back(id);
    model.nodes.push_back(std::move(n));
    return id;
  }
  std::vector<int> array_entries_ = std::vector<int>(64, 0);
};

// root { arm { reach, grasp }, base }
struct Tree : ChartBuilder {
  NodeId arm, reach, grasp, base;
  Tree() {
    arm = state(0, "arm", 2);
    reach = state(arm, "reach", 3);
    grasp = state(arm, "grasp", 4);
    base = state(0, "base", 6);
  }
};

TEST(FsmResolve, TheThreeFormsOfAStateName) {
  Tree t;
  std::string failure, hint;
  // A bare name: a child of the declaring state.
  EXPECT_EQ(detail::resolve_state(t.model, "reach", t.arm, failure, hint), t.reach);
  EXPECT_EQ(detail::resolve_state(t.model, "base", 0, failure, hint), t.base);
  // ".a.b": relative to the declaring state.
  EXPECT_EQ(detail::resolve_state(t.model, ".grasp", t.arm, failure, hint), t.grasp);
  EXPECT_EQ(detail::resolve_state(t.model, ".arm.reach", 0, failure, hint), t.reach);
  // "root.a.b" and "a.b": absolute, from wherever they are written.
  EXPECT_EQ(detail::resolve_state(t.model, "root.arm.grasp", t.base, failure, hint), t.grasp);
  EXPECT_EQ(detail::resolve_state(t.model, "arm.reach", t.arm, failure, hint), t.reach);
  EXPECT_EQ(detail::resolve_state(t.model, "root.base", t.reach, failure, hint), t.base);
  EXPECT_TRUE(failure.empty());
}

TEST(FsmResolve, AMissingPartSaysWhereItWasLookedFor) {
  Tree t;
  std::string failure, hint;
  EXPECT_EQ(detail::resolve_state(t.model, "grsap", t.arm, failure, hint), kNoNode);
  EXPECT_EQ(failure, "no state 'grsap' in root.arm");
  EXPECT_EQ(hint, "did you mean 'grasp'?");

  // The right name at the wrong level: the full path is suggested.
  EXPECT_EQ(detail::resolve_state(t.model, "reach", 0, failure, hint), kNoNode);
  EXPECT_EQ(failure, "no state 'reach' in root");
  EXPECT_EQ(hint, "there is a 'reach' at root.arm.reach; write it as 'root.arm.reach'");

  // A typo of a state elsewhere in the chart.
  EXPECT_EQ(detail::resolve_state(t.model, "root.arm.raech", t.base, failure, hint), kNoNode);
  EXPECT_EQ(failure, "no state 'raech' in root.arm");
  EXPECT_EQ(hint, "did you mean 'reach'?");
  EXPECT_EQ(detail::resolve_state(t.model, "bsae", t.arm, failure, hint), kNoNode);
  EXPECT_EQ(failure, "no state 'bsae' in root.arm");
  EXPECT_EQ(hint, "did you mean 'root.base'?");

  // Empty parts name nothing ("a..b", a lone dot).
  EXPECT_EQ(detail::resolve_state(t.model, "arm..reach", 0, failure, hint), kNoNode);
  EXPECT_EQ(failure, "no state '' in root.arm");
  EXPECT_EQ(detail::resolve_state(t.model, ".", t.arm, failure, hint), kNoNode);
  EXPECT_EQ(failure, "no state '' in root.arm");
}

TEST(FsmResolve, TransitionsGetIdsCompletionEventsAndPnOrder) {
  Tree t;
  t.connector(0, "initial", 7);
  t.transition(0, "initial", "arm", {}, 8);
  t.transition(t.arm, "initial", "reach", {}, 5);  // creates root.arm.initial (arm has sub-states)
  t.transition(t.arm, "reach", "grasp", {"e_done"}, 5);
  t.transition(0, "arm", "base", {"e_go"}, 9, 1);
  t.transition(0, "arm", "base", {"e_stop"}, 10, 5);
  EXPECT_EQ(t.resolve(), "");

  const NodeId init = t.find("root.arm.initial");
  ASSERT_NE(init, kNoNode);
  EXPECT_TRUE(t.model.nodes[static_cast<std::size_t>(init)].implicit);
  EXPECT_EQ(t.model.nodes[static_cast<std::size_t>(t.arm)].initial, init);
  // A composite target is entered at its initial connector; the file's target is kept.
  const Transition& to_arm = t.model.transitions[0];
  EXPECT_EQ(to_arm.written_tgt, t.arm);
  EXPECT_EQ(to_arm.tgt, init);
  // e_done means the completion of the transition's source.
  const Transition& done = t.model.transitions[2];
  ASSERT_EQ(done.events.size(), 1u);
  EXPECT_EQ(t.model.event_name(done.events[0]), "e_done@root.arm.reach");
  EXPECT_EQ(t.model.nodes[static_cast<std::size_t>(t.reach)].done_event, done.events[0]);
  // Higher pn first, then source order.
  EXPECT_EQ(t.model.nodes[static_cast<std::size_t>(t.arm)].out, (std::vector<TransitionId>{4, 3}));
}

TEST(FsmResolve, InitialInALeafIsNotCreated) {
  ChartBuilder c;
  const NodeId leaf = c.state(0, "leaf", 2);
  c.connector(0, "initial", 3);
  c.transition(0, "initial", "leaf", {}, 4);
  c.transition(leaf, "initial", "root.leaf", {}, 5);
  EXPECT_EQ(c.resolve(),
            "c.lua:5: err@ root.leaf[1].src: unknown source state 'initial': no state 'initial' in "
            "root.leaf [help: there is a 'initial' at root.initial; write it as 'root.initial']\n");
  EXPECT_EQ(c.find("root.leaf.initial"), kNoNode);
}

TEST(FsmResolve, UnknownNamesAndMissingEntryPoints) {
  Tree t;
  t.transition(0, "arm", "bsae", {"e_x"}, 9);
  t.transition(0, "base", "arm", {"e_y"}, 10);
  EXPECT_EQ(t.resolve(),
            "c.lua:9: err@ root[1].tgt: unknown target state 'bsae': no state 'bsae' in root "
            "[help: did you mean 'base'?]\n"
            "c.lua:1: err@ root: the root state has no 'initial' connector: nothing says where "
            "the chart starts [help: add rfsm.transition{src='initial', tgt='arm'}]\n"
            "c.lua:2: err@ root.arm: composite state has no 'initial' connector, but the "
            "transition at c.lua:10 enters it [help: add rfsm.transition{src='initial', "
            "tgt='reach'} inside root.arm, or target one of its sub-states]\n");
}

TEST(FsmResolve, AnInitialConnectorGoingNowhereAndDooOnAComposite) {
  Tree t;
  t.connector(0, "initial", 7);
  t.model.nodes[static_cast<std::size_t>(t.arm)].has_doo = true;
  t.transition(t.arm, "initial", "reach", {}, 5);
  EXPECT_EQ(t.resolve(),
            "c.lua:2: err@ root.arm: 'doo' is not allowed in a composite state (root.arm has "
            "sub-states: reach, grasp) [help: move the doo into a leaf state inside it]\n"
            "c.lua:7: err@ root.initial: the 'initial' connector has no outgoing transition: "
            "entering root would stop there [help: add rfsm.transition{src='initial', "
            "tgt='arm'}]\n");
}

}  // namespace
}  // namespace itasc::fsm
