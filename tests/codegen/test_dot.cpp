// --target dot, checked on what Graphviz itself makes of it: each generated file is rendered by
// the real `dot` to SVG, and the SVG must show what a reader of the diagram relies on (every
// task with its VKC between o1 and o2, its CC, priority and weight; every robot and object with
// its frames; generators, drivers, the solver; every state and transition of every statechart).
#include <tinyxml2.h>

#include <map>
#include <set>

#include "fixture.hpp"
#include "itasc/fsm/chart.hpp"
#include "itasc/fsm/host.hpp"

namespace itasc::codegen::testing {
namespace {

// What an SVG from Graphviz holds: one <g class="node|edge|cluster"> per element, its <title>
// the element's name ("a->b" for an edge), its <text>s the label's lines.
struct Svg {
  std::map<std::string, std::vector<std::string>> nodes, edges, clusters;

  bool has_text(const std::map<std::string, std::vector<std::string>>& in, const std::string& key,
                const std::string& text) const {
    const auto it = in.find(key);
    if (it == in.end()) return false;
    for (const std::string& t : it->second) {
      if (t == text) return true;
    }
    return false;
  }
};

void collect(const tinyxml2::XMLElement* e, Svg& svg) {
  for (const tinyxml2::XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
    const char* cls = c->Attribute("class");
    if (std::string_view(c->Name()) == "g" && cls != nullptr) {
      const tinyxml2::XMLElement* title = c->FirstChildElement("title");
      std::string name = title && title->GetText() ? title->GetText() : "";
      std::vector<std::string> texts;
      for (const tinyxml2::XMLElement* t = c->FirstChildElement("text"); t;
           t = t->NextSiblingElement("text")) {
        texts.emplace_back(t->GetText() ? t->GetText() : "");
      }
      // Edge labels may sit in an <a> wrapper in some Graphviz versions.
      for (const tinyxml2::XMLElement* a = c->FirstChildElement("g"); a;
           a = a->NextSiblingElement("g")) {
        for (const tinyxml2::XMLElement* x = a->FirstChildElement(); x;
             x = x->NextSiblingElement()) {
          for (const tinyxml2::XMLElement* t = x->FirstChildElement("text"); t;
               t = t->NextSiblingElement("text")) {
            texts.emplace_back(t->GetText() ? t->GetText() : "");
          }
        }
      }
      const std::string_view k(cls);
      auto& into = k == "node" ? svg.nodes : k == "edge" ? svg.edges : svg.clusters;
      if (k == "node" || k == "edge" || k == "cluster") {
        into[name].insert(into[name].end(), texts.begin(), texts.end());
      }
    }
    collect(c, svg);
  }
}

// Renders `dot_text` with the real Graphviz and reads the SVG back.
Svg render_svg(const std::string& dot_text, const fs::path& dir, const std::string& stem) {
  const fs::path in = dir / (stem + ".dot"), out = dir / (stem + ".svg");
  write(in, dot_text);
  const CmdRun r = shell("dot -Tsvg " + in.string() + " -o " + out.string());
  EXPECT_EQ(r.status, 0) << "dot failed on " << stem << ":\n" << r.out;
  EXPECT_EQ(r.out, "") << "dot warned on " << stem;
  tinyxml2::XMLDocument doc;
  Svg svg;
  if (doc.LoadFile(out.string().c_str()) != tinyxml2::XML_SUCCESS) {
    ADD_FAILURE() << "unreadable SVG for " << stem;
    return svg;
  }
  collect(doc.RootElement(), svg);
  return svg;
}

std::string fmt(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

class DotTarget : public ::testing::TestWithParam<std::string> {};

TEST_P(DotTarget, ModelDiagramShowsEveryEntityAndRelation) {
  Diagnostics diags;
  const auto m = load_verified(GetParam(), diags);
  ASSERT_TRUE(m && !diags.has_errors()) << render(diags);
  const auto out = generate(*m, Target::Dot, {}, diags);
  ASSERT_TRUE(out) << render(diags);
  const File* f = out->find("model.dot");
  ASSERT_NE(f, nullptr);
  TempDir tmp;
  const Svg svg = render_svg(f->text, tmp.path(), "model");

  EXPECT_TRUE(
      svg.has_text(svg.clusters, "cluster_application", "Application " + m->application.name));
  EXPECT_TRUE(svg.has_text(svg.clusters, "cluster_itasc", "iTaSC " + m->itasc.name));
  for (const model::Robot& r : m->robots) {
    EXPECT_TRUE(svg.has_text(svg.clusters, "cluster_robot:" + r.name, "Robot " + r.name)) << r.name;
    EXPECT_TRUE(svg.has_text(svg.clusters, "cluster_robot:" + r.name, r.type)) << r.name;
    EXPECT_TRUE(svg.nodes.count("joints:" + r.name)) << r.name;
  }
  for (const model::Object& o : m->objects) {
    EXPECT_TRUE(svg.has_text(svg.clusters, "cluster_object:" + o.name, "Object " + o.name))
        << o.name;
  }
  // Every entity is placed in the world by its SceneElement.
  int placements = 0;
  for (const auto& [title, texts] : svg.edges) placements += title.starts_with("world->frame:");
  EXPECT_EQ(placements, static_cast<int>(m->scene.size()));

  const std::string solver = "solver:" + m->solver.name;
  ASSERT_TRUE(svg.nodes.count(solver));
  EXPECT_TRUE(svg.has_text(svg.nodes, solver, m->solver.type));
  for (const model::Task& t : m->tasks) {
    const model::TaskSetting& s = m->task_settings[t.setting];
    const std::string setting =
        "priority " + std::to_string(s.priority) + ", weight " + fmt(s.weight);
    EXPECT_TRUE(svg.has_text(svg.clusters, "cluster_task:" + t.name, "Task " + t.name)) << t.name;
    EXPECT_TRUE(svg.has_text(svg.clusters, "cluster_task:" + t.name, setting)) << t.name;
    EXPECT_TRUE(svg.has_text(svg.nodes, "cc:" + t.name, "CC " + t.cc.type)) << t.name;
    EXPECT_TRUE(svg.has_text(svg.edges, "cc:" + t.name + "->" + solver, setting)) << t.name;
    if (t.vkc) {
      std::string chain;
      for (model::ChainPrimitive p : t.vkc->chain) {
        chain += (chain.empty() ? "" : " ") + std::string(model::to_string(p));
      }
      EXPECT_TRUE(svg.has_text(svg.nodes, "vkc:" + t.name, "VKC " + t.vkc->type)) << t.name;
      EXPECT_TRUE(svg.has_text(svg.nodes, "vkc:" + t.name, chain)) << t.name;
      const std::string o1 = "frame:" + s.o1->entity.name + "." + s.o1->frame;
      const std::string o2 = "frame:" + s.o2->entity.name + "." + s.o2->frame;
      EXPECT_TRUE(svg.has_text(svg.nodes, o1, s.o1->frame)) << t.name;
      EXPECT_TRUE(svg.has_text(svg.nodes, o2, s.o2->frame)) << t.name;
      EXPECT_TRUE(svg.has_text(svg.edges, o1 + "->vkc:" + t.name, "o1")) << t.name;
      EXPECT_TRUE(svg.has_text(svg.edges, "vkc:" + t.name + "->" + o2, "o2")) << t.name;
      EXPECT_TRUE(svg.edges.count("vkc:" + t.name + "->cc:" + t.name)) << t.name;
    } else {
      EXPECT_TRUE(svg.edges.count("joints:" + s.robot->name + "->cc:" + t.name)) << t.name;
    }
  }
  for (const model::SetpointGenerator& g : m->setpoint_generators) {
    EXPECT_TRUE(svg.has_text(svg.nodes, "generator:" + g.name, g.type)) << g.name;
    EXPECT_TRUE(svg.edges.count("generator:" + g.name + "->cc:" + g.task.name)) << g.name;
  }
  for (const model::Driver& d : m->drivers) {
    EXPECT_TRUE(svg.edges.count("driver:" + d.name + "->joints:" + d.robot.name)) << d.name;
  }
}

// Each level's statechart: every state (a leaf as a node, a composite as a cluster) and every
// transition as an edge labelled with its events, compared with the chart as the runtime loads it.
TEST_P(DotTarget, StatechartDiagramsShowEveryStateAndTransition) {
  Diagnostics diags;
  const auto m = load_verified(GetParam(), diags);
  ASSERT_TRUE(m && !diags.has_errors()) << render(diags);
  const auto out = generate(*m, Target::Dot, {}, diags);
  ASSERT_TRUE(out) << render(diags);

  std::vector<std::pair<std::string, std::string>> levels;  // output file, FSM file
  if (m->application.fsm) levels.emplace_back("fsm_application.dot", m->application.fsm->file);
  if (m->itasc.fsm) levels.emplace_back("fsm_itasc.dot", m->itasc.fsm->file);
  for (const model::Task& t : m->tasks) {
    if (t.fsm) levels.emplace_back("fsm_task_" + t.name + ".dot", t.fsm->file);
  }
  ASSERT_FALSE(levels.empty());
  TempDir tmp;
  for (const auto& [name, file] : levels) {
    SCOPED_TRACE(name);
    const File* f = out->find(name);
    ASSERT_NE(f, nullptr);
    fsm::FsmHost host(m->base_dir);
    Diagnostics d;
    fsm::ChartLoadOptions lo;
    lo.warn_unraised_events = false;
    const auto chart = host.load(file, d, lo);
    ASSERT_NE(chart, nullptr) << render(d);
    const fsm::ChartModel& cm = chart->model();
    const Svg svg = render_svg(f->text, tmp.path(), name);
    int states = 0;
    for (const fsm::Node& n : cm.nodes) {
      if (n.is_composite()) {
        EXPECT_TRUE(svg.has_text(svg.clusters, "cluster_" + n.fqn, n.name)) << n.fqn;
      } else if (n.is_state()) {
        EXPECT_TRUE(svg.has_text(svg.nodes, n.fqn, n.name)) << n.fqn;
      } else {
        EXPECT_TRUE(svg.nodes.count(n.fqn)) << n.fqn;
      }
      states += n.is_state();
    }
    EXPECT_GT(states, 3);
    for (const fsm::Transition& t : cm.transitions) {
      const fsm::Node& s = cm.nodes[static_cast<std::size_t>(t.src)];
      const fsm::Node& g = cm.nodes[static_cast<std::size_t>(t.written_tgt)];
      const std::string edge = (s.is_composite() ? s.fqn + "#anchor" : s.fqn) + "->" +
                               (g.is_composite() ? g.fqn + "#anchor" : g.fqn);
      ASSERT_TRUE(svg.edges.count(edge)) << edge;
      std::string events;
      for (fsm::EventId e : t.events) events += (events.empty() ? "" : ", ") + cm.event_name(e);
      if (events.empty()) continue;
      // Graphviz keeps a label on one line unless it holds a line break: the label is one text.
      bool found = false;
      for (const std::string& text : svg.edges.at(edge)) found |= text.find(events) == 0;
      EXPECT_TRUE(found) << edge << " lacks " << events;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Examples, DotTarget,
                         ::testing::Values("examples/02_open_drawer/app.lua",
                                           "tests/corpus/paper_listings/app.lua"),
                         [](const auto& info) {
                           return info.index == 0 ? std::string("open_drawer")
                                                  : std::string("paper_listings");
                         });

}  // namespace
}  // namespace itasc::codegen::testing
