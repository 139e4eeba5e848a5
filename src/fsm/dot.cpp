// Graphviz export of a chart (the paper's fig. 3 style: composites as clusters).
#include <sstream>

#include "itasc/fsm/chart.hpp"

namespace itasc::fsm {

namespace {

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

// Edges need a node; a cluster is represented by an invisible anchor inside it.
std::string anchor(const ChartModel& m, NodeId id) {
  const Node& n = m.nodes[static_cast<std::size_t>(id)];
  return quoted(n.is_composite() ? n.fqn + "#anchor" : n.fqn);
}

void emit(const ChartModel& m, NodeId id, std::ostream& out, int indent) {
  const Node& n = m.nodes[static_cast<std::size_t>(id)];
  const std::string pad(static_cast<std::size_t>(indent) * 2, ' ');
  if (n.is_composite()) {
    out << pad << "subgraph " << quoted("cluster_" + n.fqn) << " {\n";
    out << pad << "  label=" << quoted(n.name) << "; style=rounded;\n";
    out << pad << "  " << anchor(m, id) << " [shape=point, style=invis, width=0];\n";
    for (NodeId c : n.children) emit(m, c, out, indent + 1);
    out << pad << "}\n";
  } else if (n.is_connector()) {
    out << pad << quoted(n.fqn) << " [shape=point, width=0.15, xlabel=" << quoted(n.name) << "];\n";
  } else {
    out << pad << quoted(n.fqn) << " [shape=box, style=rounded, label=" << quoted(n.name) << "];\n";
  }
}

}  // namespace

std::string to_dot(const ChartModel& m) {
  std::ostringstream out;
  out << "digraph " << quoted(m.file) << " {\n  compound=true;\n  node [fontname=Helvetica];\n"
      << "  edge [fontname=Helvetica, fontsize=10];\n";
  if (!m.nodes.empty()) emit(m, 0, out, 1);
  for (const Transition& t : m.transitions) {
    if (t.src == kNoNode || t.written_tgt == kNoNode) continue;
    std::string label;
    for (EventId e : t.events) label += (label.empty() ? "" : ", ") + m.event_name(e);
    if (t.has_guard) label += " [guard]";
    if (t.pn != 0) label += " pn=" + std::to_string(t.pn);
    out << "  " << anchor(m, t.src) << " -> " << anchor(m, t.written_tgt) << " [label=" << quoted(label);
    const Node& s = m.nodes[static_cast<std::size_t>(t.src)];
    const Node& d = m.nodes[static_cast<std::size_t>(t.written_tgt)];
    if (s.is_composite()) out << ", ltail=" << quoted("cluster_" + s.fqn);
    if (d.is_composite()) out << ", lhead=" << quoted("cluster_" + d.fqn);
    out << "];\n";
  }
  out << "}\n";
  return out.str();
}

}  // namespace itasc::fsm
