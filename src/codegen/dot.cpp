// --target dot: the model as Graphviz graphs. model.dot is the object diagram of the application
// in the structure of the paper's fig. 2 (Application holding setpoint generators, drivers and the
// iTaSC level; iTaSC holding robots, objects, the scene, tasks and the solver; each Task its VKC,
// CC and FSM), with the relations drawn as edges: o1 -> VKC -> o2, VKC -> CC, CC -> Solver with
// the task's priority and weight, generators feeding CCs, drivers driving robots. fsm_*.dot are
// the statecharts, one per level that has one (fig. 3), drawn by the statechart layer's to_dot.
#include <algorithm>
#include <sstream>

#include "common.hpp"
#include "itasc/core/source.hpp"
#include "itasc/fsm/chart.hpp"
#include "itasc/fsm/host.hpp"

namespace itasc::codegen::detail {

namespace {

std::string q(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}

std::string join(const std::vector<std::string>& v, std::string_view sep) {
  std::string out;
  for (const std::string& s : v) out += (out.empty() ? "" : std::string(sep)) + s;
  return out;
}

std::string frame_id(const std::string& entity, const std::string& frame) {
  return "frame:" + entity + "." + frame;
}
std::string joints_id(const std::string& robot) { return "joints:" + robot; }

struct ChartFile {
  std::string label;   // "application", "itasc", "task pull_drawer_handle"
  std::string output;  // "fsm_application.dot"
  std::string file;    // the FSM file
};

std::vector<ChartFile> chart_files(const model::Model& m) {
  std::vector<ChartFile> out;
  if (m.application.fsm)
    out.push_back({"application", "fsm_application.dot", m.application.fsm->file});
  if (m.itasc.fsm) out.push_back({"itasc", "fsm_itasc.dot", m.itasc.fsm->file});
  for (const model::Task& t : m.tasks) {
    if (t.fsm)
      out.push_back({"task " + t.name, "fsm_task_" + identifier(t.name) + ".dot", t.fsm->file});
  }
  return out;
}

std::string model_dot(const model::Model& m, const Deployment& d) {
  std::ostringstream o;
  o << "digraph " << q(m.application.name) << " {\n"
    << "  graph [rankdir=LR, compound=true, fontname=Helvetica, fontsize=11];\n"
    << "  node [fontname=Helvetica, fontsize=10];\n"
    << "  edge [fontname=Helvetica, fontsize=9];\n";
  auto level_label = [](std::string_view kind, const model::LevelBase& l) {
    std::string s = std::string(kind) + " " + l.name;
    if (l.fsm) s += "\nFSM " + base_name(l.fsm->uri);
    return s;
  };
  o << "  subgraph \"cluster_application\" {\n    label="
    << q(level_label("Application", m.application)) << "; style=rounded;\n";
  for (const model::SetpointGenerator& g : m.setpoint_generators) {
    o << "    " << q("generator:" + g.name)
      << " [shape=box, label=" << q("SetpointGenerator " + g.name + "\n" + g.type) << "];\n";
  }
  for (std::size_t i = 0; i < m.drivers.size(); ++i) {
    const model::Driver& dr = m.drivers[i];
    const std::string type = i < d.drivers.size() ? d.drivers[i].type : dr.type;
    o << "    " << q("driver:" + dr.name)
      << " [shape=box, label=" << q("Driver " + dr.name + "\n" + type) << "];\n";
  }

  o << "    subgraph \"cluster_itasc\" {\n      label=" << q(level_label("iTaSC", m.itasc))
    << "; style=rounded;\n";
  o << "      \"world\" [shape=doublecircle, label=\"world\", width=0.3];\n";
  // Robots and objects with the frames the model uses (o1, o2, the placed root link).
  auto entity_cluster = [&](const EntityFacts& e, bool robot) {
    std::vector<std::string> frames{e.root_link};
    for (const model::TaskSetting& s : m.task_settings) {
      for (const auto* f : {&s.o1, &s.o2}) {
        if (*f && (*f)->entity.name == e.component.name &&
            std::find(frames.begin(), frames.end(), (*f)->frame) == frames.end()) {
          frames.push_back((*f)->frame);
        }
      }
    }
    const std::string kind = robot ? "robot" : "object";
    o << "      subgraph " << q("cluster_" + kind + ":" + e.component.name) << " {\n        label="
      << q(std::string(robot ? "Robot " : "Object ") + e.component.name + "\n" + e.component.type)
      << "; style=filled; fillcolor=" << (robot ? "\"#e8f0ff\"" : "\"#fff4e0\"") << ";\n";
    for (const std::string& f : frames) {
      o << "        " << q(frame_id(e.component.name, f)) << " [shape=ellipse, label=" << q(f)
        << "];\n";
    }
    if (robot) {
      o << "        " << q(joints_id(e.component.name))
        << " [shape=box3d, label=" << q("joints (" + std::to_string(e.joints.size()) + ")")
        << "];\n";
    }
    o << "      }\n";
  };
  for (const EntityFacts& e : d.robots) entity_cluster(e, true);
  for (const EntityFacts& e : d.objects) entity_cluster(e, false);
  for (const model::ScenePlacement& s : m.scene) {
    const bool robot = s.entity.kind == model::EntityKind::Robot;
    const auto& list = robot ? d.robots : d.objects;
    if (s.entity.index >= list.size()) continue;
    const EntityFacts& e = list[s.entity.index];
    o << "      \"world\" -> " << q(frame_id(e.component.name, e.root_link))
      << " [style=dashed, label="
      << q("SceneElement p = (" + number(s.position[0]) + ", " + number(s.position[1]) + ", " +
           number(s.position[2]) + ")")
      << "];\n";
  }

  o << "      " << q("solver:" + m.solver.name)
    << " [shape=box, style=bold, label=" << q("Solver " + m.solver.name + "\n" + m.solver.type)
    << "];\n";
  for (std::size_t i = 0; i < m.tasks.size(); ++i) {
    const model::Task& t = m.tasks[i];
    const model::TaskSetting& s = m.task_settings[t.setting];
    const TaskFacts& tf = d.tasks[i];
    const std::string setting =
        "priority " + std::to_string(s.priority) + ", weight " + number(s.weight);
    std::string label = "Task " + t.name + "\n" + setting;
    if (t.fsm) label += "\nFSM " + base_name(t.fsm->uri);
    o << "      subgraph " << q("cluster_task:" + t.name) << " {\n        label=" << q(label)
      << "; style=rounded;\n";
    if (t.vkc) {
      o << "        " << q("vkc:" + t.name)
        << " [shape=box, label=" << q("VKC " + t.vkc->type + "\n" + join(tf.chain, " ")) << "];\n";
    }
    o << "        " << q("cc:" + t.name) << " [shape=box, label=" << q("CC " + t.cc.type) << "];\n";
    o << "      }\n";
    if (t.vkc && s.o1 && s.o2) {
      o << "      " << q(frame_id(s.o1->entity.name, s.o1->frame)) << " -> " << q("vkc:" + t.name)
        << " [label=\"o1\"];\n";
      o << "      " << q("vkc:" + t.name) << " -> " << q(frame_id(s.o2->entity.name, s.o2->frame))
        << " [label=\"o2\"];\n";
      o << "      " << q("vkc:" + t.name) << " -> " << q("cc:" + t.name)
        << " [label=" << q("chi_f (" + std::to_string(tf.outputs) + ")") << "];\n";
    } else if (s.robot) {
      o << "      " << q(joints_id(s.robot->name)) << " -> " << q("cc:" + t.name)
        << " [label=" << q("q (" + std::to_string(tf.outputs) + ")") << "];\n";
    }
    o << "      " << q("cc:" + t.name) << " -> " << q("solver:" + m.solver.name)
      << " [label=" << q(setting) << "];\n";
  }
  for (const EntityFacts& e : d.robots) {
    o << "      " << q("solver:" + m.solver.name) << " -> " << q(joints_id(e.component.name))
      << " [label=\"qdot\"];\n";
  }
  o << "    }\n";
  for (const model::SetpointGenerator& g : m.setpoint_generators) {
    o << "    " << q("generator:" + g.name) << " -> " << q("cc:" + g.task.name)
      << " [label=\"y_d, ydot_d\"];\n";
  }
  for (const model::Driver& dr : m.drivers) {
    o << "    " << q("driver:" + dr.name) << " -> " << q(joints_id(dr.robot.name))
      << " [label=\"q measured, qdot command\", dir=both];\n";
  }
  o << "  }\n}\n";
  return o.str();
}

}  // namespace

Output generate_dot(const model::Model& m, const Deployment& d, const Options& options,
                    Diagnostics& diags) {
  Output out;
  out.files.push_back({"model.dot", model_dot(m, d)});

  // The statecharts, loaded as the runtime loads them (one sandbox with every model folder).
  const std::vector<ChartFile> charts = chart_files(m);
  std::string readme =
      "Graphviz diagrams of " + (options.model_label.empty() ? m.file : options.model_label) +
      " (itasc generate --target dot).\n\n"
      "  model.dot  the application: levels, robots and objects with their frames, tasks (VKC\n"
      "             between o1 and o2, CC, priority, weight), setpoint generators, drivers, "
      "solver\n";
  if (!charts.empty()) {
    fsm::FsmHost host(m.base_dir.empty() ? "." : m.base_dir);
    for (const ChartFile& c : charts)
      host.sandbox().add_root(parent_dir(c.file).empty() ? "." : parent_dir(c.file));
    fsm::ChartLoadOptions lo;
    lo.warn_unraised_events = false;
    for (const ChartFile& c : charts) {
      Diagnostics local;
      std::unique_ptr<fsm::Chart> chart = host.load(c.file, local, lo);
      for (const Diagnostic& x : local.items()) {
        if (x.severity == Severity::Error) diags.add(x);
      }
      if (!chart) continue;
      fsm::ChartModel cm = chart->model();
      cm.file = c.label + ": " + base_name(c.file);
      out.files.push_back({c.output, fsm::to_dot(cm)});
      readme += "  " + c.output +
                std::string(c.output.size() < 10 ? 10 - c.output.size() : 1, ' ') +
                " the statechart of the " + c.label + " level (" + base_name(c.file) + ")\n";
    }
  }
  readme += "\nRender: dot -Tsvg model.dot -o model.svg (Debian package graphviz)\n";
  out.files.push_back({"README.txt", readme});
  return out;
}

}  // namespace itasc::codegen::detail
