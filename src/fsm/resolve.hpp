// Internal: name resolution of a walked chart, with no Lua in it. The table walker (loader.cpp)
// fills a ChartModel with the nodes it found and a RawTransition per transition as written; this
// turns the names into node ids, creates the implicit `initial` connectors rFSM creates, sorts
// outgoing transitions by pn and reports what cannot be resolved. Tests drive it directly
// (tests/fsm/test_resolve.cpp), on models built by hand.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "itasc/core/diagnostic.hpp"
#include "itasc/fsm/chart.hpp"

namespace itasc::fsm::detail {

// A transition as written in the file; model.transitions[id] already has its path, pn and where.
struct RawTransition {
  TransitionId id = 0;
  NodeId owner = kNoNode;  // the state whose table lists it
  std::string src, tgt;
  std::vector<std::string> events;
};

// A state name as rFSM reads it, in the scope of `owner`: "name" (a child of the owner), ".a.b"
// (relative to it), "root.a.b" or "a.b" (absolute). kNoNode when it names nothing; `failure`
// then says which part is missing ("no state 'x' in root.a") and `hint` suggests a fix (a close
// name among the children, or the same name elsewhere with its full path), or is empty.
NodeId resolve_state(const ChartModel& model, std::string_view text, NodeId owner,
                     std::string& failure, std::string& hint);

// Resolves every transition of `raw` into model.transitions, adds implicit `initial` connectors,
// the completion events (e_done@fqn) and the checks that need resolved names: unknown sources and
// targets, doo in a composite, composites without an entry point. Nodes it appends are listed at
// the end of model.nodes (the caller pads per-node side tables).
void resolve_chart(ChartModel& model, std::vector<RawTransition>& raw, Diagnostics& diags);

}  // namespace itasc::fsm::detail
