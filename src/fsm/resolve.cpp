// Name resolution of a walked chart (no Lua): see resolve.hpp.
#include "resolve.hpp"

#include <algorithm>

#include "itasc/core/suggest.hpp"

namespace itasc::fsm::detail {

namespace {

const Node& node_of(const ChartModel& m, NodeId id) {
  return m.nodes[static_cast<std::size_t>(id)];
}
Node& node_of(ChartModel& m, NodeId id) { return m.nodes[static_cast<std::size_t>(id)]; }

NodeId child_named(const ChartModel& m, NodeId parent, std::string_view name) {
  for (NodeId c : node_of(m, parent).children) {
    if (node_of(m, c).name == name) return c;
  }
  return kNoNode;
}

std::vector<std::string> child_names(const ChartModel& m, NodeId parent) {
  std::vector<std::string> out;
  for (NodeId c : node_of(m, parent).children) out.push_back(node_of(m, c).name);
  return out;
}

// Maybe the right name at the wrong level, or a typo of a state elsewhere.
std::string hint_elsewhere(const ChartModel& m, const std::string& part) {
  std::vector<std::string> fqns, short_names;
  for (const Node& n : m.nodes) {
    if (n.parent == kNoNode) continue;
    if (n.name == part)
      return "there is a '" + part + "' at " + n.fqn + "; write it as '" + n.fqn + "'";
    fqns.push_back(n.fqn);
    short_names.push_back(n.name);
  }
  if (auto match = closest_match(part, short_names)) {
    const auto i = static_cast<std::size_t>(
        std::find(short_names.begin(), short_names.end(), *match) - short_names.begin());
    return "did you mean '" + fqns[i] + "'?";
  }
  return {};
}

std::string first_child_state(const ChartModel& m, NodeId c) {
  for (NodeId k : node_of(m, c).children) {
    if (node_of(m, k).is_state()) return node_of(m, k).name;
  }
  return "...";
}

// As rFSM: `src = 'initial'` creates the connector, but only in a state that has sub-states (a
// leaf's table does not become composite by it).
void add_implicit_initial(ChartModel& m, NodeId owner, const SourceRegion& where) {
  if (node_of(m, owner).initial != kNoNode || !node_of(m, owner).is_composite() ||
      child_named(m, owner, "initial") != kNoNode) {
    return;
  }
  const auto c = static_cast<NodeId>(m.nodes.size());
  Node n;
  n.name = "initial";
  n.fqn = node_of(m, owner).fqn + ".initial";
  n.kind = NodeKind::Connector;
  n.parent = owner;
  n.depth = node_of(m, owner).depth + 1;
  n.implicit = true;
  n.where = where;
  m.nodes.push_back(std::move(n));
  node_of(m, owner).children.push_back(c);
  node_of(m, owner).initial = c;
}

}  // namespace

NodeId resolve_state(const ChartModel& m, std::string_view text_in, NodeId owner,
                     std::string& failure, std::string& hint) {
  const std::string text(text_in);
  std::vector<std::string> parts;
  NodeId at = owner;
  if (text.find('.') == std::string::npos) {
    parts.push_back(text);
  } else {
    std::size_t start = 0;
    if (text[0] == '.') {
      start = 1;
    } else {
      at = 0;
    }
    while (start <= text.size()) {
      const std::size_t dot = text.find('.', start);
      parts.push_back(
          text.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
      if (dot == std::string::npos) break;
      start = dot + 1;
    }
    if (text[0] != '.' && !parts.empty() && parts[0] == "root") parts.erase(parts.begin());
  }
  for (const std::string& p : parts) {
    const NodeId next = p.empty() ? kNoNode : child_named(m, at, p);
    if (next == kNoNode) {
      failure = "no state '" + p + "' in " + node_of(m, at).fqn;
      hint = did_you_mean(p, child_names(m, at));
      if (hint.empty()) hint = hint_elsewhere(m, p);
      return kNoNode;
    }
    at = next;
  }
  return at;
}

void resolve_chart(ChartModel& model, std::vector<RawTransition>& raw, Diagnostics& diags) {
  auto node = [&model](NodeId id) -> Node& { return node_of(model, id); };
  // Sources first: `initial` is created when a transition starts from it.
  std::vector<bool> src_ok(raw.size(), false);
  std::vector<NodeId> unresolved_out;  // sources of transitions whose target is unknown
  for (std::size_t i = 0; i < raw.size(); ++i) {
    RawTransition& r = raw[i];
    Transition& t = model.transitions[static_cast<std::size_t>(r.id)];
    t.src_text = r.src;
    t.tgt_text = r.tgt;
    if (r.src == "initial") add_implicit_initial(model, r.owner, t.where);
    std::string failure, hint;
    t.src = resolve_state(model, r.src, r.owner, failure, hint);
    if (t.src == kNoNode) {
      diags.error(t.path + ".src", "unknown source state '" + r.src + "': " + failure, t.where,
                  hint);
    } else {
      src_ok[i] = true;
    }
  }
  for (std::size_t i = 0; i < raw.size(); ++i) {
    RawTransition& r = raw[i];
    Transition& t = model.transitions[static_cast<std::size_t>(r.id)];
    std::string failure, hint;
    t.written_tgt = resolve_state(model, r.tgt, r.owner, failure, hint);
    if (t.written_tgt == kNoNode) {
      if (src_ok[i]) unresolved_out.push_back(t.src);
      diags.error(t.path + ".tgt", "unknown target state '" + r.tgt + "': " + failure, t.where,
                  hint);
      continue;
    }
    t.tgt = t.written_tgt;
    if (node(t.tgt).is_composite()) t.tgt = node(t.tgt).initial;  // may be kNoNode: checked below
    for (std::string& e : r.events) {
      if (e == "e_done" && src_ok[i]) e = "e_done@" + node(t.src).fqn;
      t.events.push_back(model.intern_event(e));
    }
    if (src_ok[i]) node(t.src).out.push_back(r.id);
  }
  for (Node& n : model.nodes) {
    std::stable_sort(n.out.begin(), n.out.end(), [&model](TransitionId a, TransitionId b) {
      return model.transitions[static_cast<std::size_t>(a)].pn >
             model.transitions[static_cast<std::size_t>(b)].pn;
    });
  }
  for (Node& n : model.nodes) {
    if (n.is_leaf()) n.done_event = model.intern_event("e_done@" + n.fqn);
    if (n.is_composite() && n.has_doo) {
      std::string subs;
      for (NodeId c : n.children) {
        if (node(c).is_state()) subs += (subs.empty() ? "" : ", ") + node(c).name;
      }
      diags.error(
          n.fqn,
          "'doo' is not allowed in a composite state (" + n.fqn + " has sub-states: " + subs + ")",
          n.where, "move the doo into a leaf state inside it");
    }
  }
  // Where a composite must say where to start.
  std::vector<bool> reported(model.nodes.size(), false);
  if (node(0).initial == kNoNode) {
    reported[0] = true;
    diags.error("root",
                "the root state has no 'initial' connector: nothing says where the chart starts",
                node(0).where,
                "add rfsm.transition{src='initial', tgt='" + first_child_state(model, 0) + "'}");
  }
  for (const Transition& t : model.transitions) {
    if (t.written_tgt == kNoNode || t.tgt != kNoNode) continue;
    const auto c = static_cast<std::size_t>(t.written_tgt);
    if (reported[c]) continue;
    reported[c] = true;
    diags.error(node(t.written_tgt).fqn,
                "composite state has no 'initial' connector, but the transition at " +
                    t.where.file + ":" + std::to_string(t.where.line) + " enters it",
                node(t.written_tgt).where,
                "add rfsm.transition{src='initial', tgt='" +
                    first_child_state(model, t.written_tgt) + "'} inside " +
                    node(t.written_tgt).fqn + ", or target one of its sub-states");
  }
  for (std::size_t i = 0; i < model.nodes.size(); ++i) {
    const Node& n = model.nodes[i];
    if (n.is_composite() && n.initial != kNoNode && node(n.initial).out.empty() &&
        std::find(unresolved_out.begin(), unresolved_out.end(), n.initial) ==
            unresolved_out.end()) {
      diags.error(n.fqn + ".initial",
                  "the 'initial' connector has no outgoing transition: entering " + n.fqn +
                      " would stop there",
                  node(n.initial).where,
                  "add rfsm.transition{src='initial', tgt='" +
                      first_child_state(model, static_cast<NodeId>(i)) + "'}");
    }
  }
}

}  // namespace itasc::fsm::detail
