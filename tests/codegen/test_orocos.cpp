// --target orocos. Orocos RTT is not in Debian 12, so the deployment cannot run here; these tests
// check what can be checked without it (docs/orocos.md, "What the tests check"): golden files
// of the drawer application, the script's structure against a table of the original's ports,
// both script forms equal, every .cpf read back by our reader, a renamed task.
#include <tinyxml2.h>

#include <algorithm>
#include <map>
#include <regex>
#include <set>

#include "fixture.hpp"
#include "itasc/codegen/deployment.hpp"
#include "itasc/core/source.hpp"
#include "itasc/runtime/properties.hpp"

namespace itasc::codegen::testing {
namespace {

const std::string kDrawer = "examples/02_open_drawer/app.lua";

Output generated(const std::string& app = kDrawer) {
  Diagnostics diags;
  const auto m = load_verified(app, diags);
  EXPECT_TRUE(m && !diags.has_errors()) << render(diags);
  if (!m) return {};
  auto out = generate(*m, Target::Orocos, {}, diags);
  EXPECT_TRUE(out) << render(diags);
  return out ? *out : Output{};
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// ---------------------------------------------------------------------------------------------
// The original's ports, by component type (docs/orocos.md; SubRobot, pr2Robot, pr2connect,
// nAxesGeneratorPos, TimerComponent) and, for the Lua supervisors, by role.

std::set<std::string> ports_of(const std::string& type, const std::string& name) {
  const std::set<std::string> subrobot = {"qdot", "objectFramesPort", "q", "JuXudot",
                                          "Wq",   "q_from_robot"};
  auto events = [](const std::string& level) {
    std::set<std::string> s;
    for (const char* k : {"common", "priority", "trigger"}) {
      for (const char* d : {"in", "out"}) s.insert(level + "_" + k + "_events_" + d);
    }
    return s;
  };
  if (type == "OCL::TimerComponent") return {"timeout"};
  if (type == "OCL::LuaComponent") {
    if (name == "application_supervisor" || name == "itasc_supervisor") {
      auto s = events(name.substr(0, name.find("_supervisor")));
      s.insert("trigger");
      s.insert("currentState");
      return s;
    }
    if (name == "event_firer") return {"ros_common_events_in", "ros_priority_events_in"};
    if (name.ends_with("_supervisor")) return events(name.substr(0, name.size() - 11));
  }
  if (type == "iTaSC::pr2Robot") {
    auto s = subrobot;
    for (const char* p :
         {"qdot_to_robot", "joint_names", "deltaqdot_in", "base_frame", "world_frame"})
      s.insert(p);
    return s;
  }
  if (type == "iTaSC::pr2connect") {
    std::set<std::string> s = {"q_msr_std",
                               "qdot_in",
                               "joint_names",
                               "deltaqdot",
                               "base_frame",
                               "world_frame",
                               "joint_state_from_robot",
                               "base_combinedtwist"};
    std::vector<std::string> joints = {"torso_lift", "head_pan", "head_tilt"};
    for (const char* side : {"l_", "r_"}) {
      for (const char* j : {"shoulder_pan", "shoulder_lift", "upper_arm_roll", "elbow_flex",
                            "forearm_roll", "wrist_flex", "wrist_roll"}) {
        joints.push_back(std::string(side) + j);
      }
    }
    for (const std::string& j : joints) {
      s.insert(j + "_joint_qdot");
      s.insert(j + "_joint_e");
    }
    return s;
  }
  if (type.ends_with("::nAxesGeneratorPos")) {
    return {"nAxesSensorPosition", "nAxesJointPosition", "nAxesDesiredVelocity", "moveFinished"};
  }
  return {};
}

// The PR2 driver's topics, by port ([R1]).
std::string topic_of(const std::string& port) {
  if (port == "joint_state_from_robot") return "/joint_states";
  if (port.ends_with("_joint_qdot"))
    return "/" + port.substr(0, port.size() - 11) + "_velocity_controller/command";
  if (port.ends_with("_joint_e"))
    return "/" + port.substr(0, port.size() - 8) + "_velocity_controller/state";
  return "?";
}

struct Ops {
  std::vector<std::string> statements;            // code lines, in order
  std::map<std::string, std::string> components;  // name -> type
  std::map<std::string, int> loads;
};

Ops parse_ops(const std::string& text) {
  Ops ops;
  static const std::regex load(R"re(^loadComponent\("([^"]+)", "([^"]+)"\)$)re");
  for (const std::string& l : lines(text)) {
    if (l.empty() || l[0] == '#') continue;
    ops.statements.push_back(l);
    std::smatch mt;
    if (std::regex_match(l, mt, load)) {
      ops.components[mt[1]] = mt[2];
      ++ops.loads[mt[1]];
    }
  }
  return ops;
}

std::size_t index_of(const Ops& ops, const std::string& prefix) {
  for (std::size_t i = 0; i < ops.statements.size(); ++i) {
    if (ops.statements[i].starts_with(prefix)) return i;
  }
  ADD_FAILURE() << "no statement starting with " << prefix;
  return ops.statements.size();
}

TEST(OrocosTarget, GoldenFilesOfTheDrawerApplication) {
  const Output out = generated();
  const fs::path golden = fs::path("tests/codegen/golden/orocos/open_drawer");
  if (std::getenv("ITASC_UPDATE_GOLDEN")) {
    fs::remove_all(golden);
    for (const File& f : out.files) {
      fs::create_directories((golden / f.path).parent_path());
      write(golden / f.path, f.text);
    }
  }
  std::set<std::string> expected, got;
  for (const auto& e : fs::recursive_directory_iterator(golden)) {
    if (e.is_regular_file()) expected.insert(fs::relative(e.path(), golden).string());
  }
  for (const File& f : out.files) {
    got.insert(f.path);
    EXPECT_EQ(f.text, slurp(golden / f.path))
        << f.path << " differs from its golden file; after a "
        << "deliberate change: ITASC_UPDATE_GOLDEN=1, review the diff";
  }
  EXPECT_EQ(got, expected);
}

TEST(OrocosTarget, EveryConnectionNamesALoadedComponentAndAPortOfItsType) {
  const Output out = generated();
  const File* f = out.find("deploy.ops");
  ASSERT_NE(f, nullptr);
  const Ops ops = parse_ops(f->text);
  for (const auto& [name, n] : ops.loads) EXPECT_EQ(n, 1) << name << " loaded " << n << " times";

  static const std::regex connect(
      R"re(^connect\("([^".]+)\.([^"]+)", "([^".]+)\.([^"]+)", (\w+)\)$)re");
  static const std::regex stream(R"re(^stream\("([^".]+)\.([^"]+)", roscp\)$)re");
  static const std::regex policy(R"re(^var ConnPolicy (\w+)$)re");
  static const std::regex topic(R"re(^roscp\.name_id = "([^"]+)"$)re");
  std::set<std::string> policies;
  std::string current_topic;
  int connects = 0, streams = 0;
  auto port_ok = [&](const std::string& comp, const std::string& port, const std::string& line) {
    ASSERT_TRUE(ops.components.count(comp)) << line << ": " << comp << " is not loaded";
    const auto ports = ports_of(ops.components.at(comp), comp);
    EXPECT_TRUE(ports.count(port))
        << line << ": " << ops.components.at(comp) << " has no port " << port;
  };
  for (const std::string& l : ops.statements) {
    std::smatch mt;
    if (std::regex_match(l, mt, policy)) policies.insert(mt[1]);
    if (std::regex_match(l, mt, topic)) current_topic = mt[1];
    if (std::regex_match(l, mt, connect)) {
      ++connects;
      port_ok(mt[1], mt[2], l);
      port_ok(mt[3], mt[4], l);
      EXPECT_TRUE(policies.count(mt[5])) << l << ": policy " << mt[5] << " not declared before";
    } else if (std::regex_match(l, mt, stream)) {
      ++streams;
      port_ok(mt[1], mt[2], l);
      EXPECT_TRUE(policies.count("roscp")) << l;
      EXPECT_EQ(current_topic, topic_of(mt[2])) << l;
    } else if (l.starts_with("connect(") || l.starts_with("stream(")) {
      ADD_FAILURE() << "unparsed: " << l;
    }
  }
  // 8 between the levels, 6 per task, 2 moveFinished, 6 robot <-> driver; 1 + 2 x 17 streams.
  EXPECT_EQ(connects, 8 + 6 * 4 + 2 + 6);
  EXPECT_EQ(streams, 1 + 2 * 17);
}

TEST(OrocosTarget, ComponentsConfiguredOnceAndTheSceneComposedInTheOriginalsOrder) {
  Diagnostics diags;
  const auto m = load_verified(kDrawer, diags);
  ASSERT_TRUE(m);
  const Output out = generated();
  const Ops ops = parse_ops(out.find("deploy.ops")->text);

  // Properties: once per model component, from a file the output holds.
  static const std::regex update(
      R"re(^(\w+)\.marshalling\.updateProperties\(rospack\.find\("drawer_opening"\) \+ "/([^"]+)"\)$)re");
  std::map<std::string, int> updated;
  for (const std::string& l : ops.statements) {
    std::smatch mt;
    if (std::regex_match(l, mt, update)) {
      ++updated[mt[1]];
      EXPECT_NE(out.find(mt[2].str()), nullptr) << l;
      EXPECT_LT(index_of(ops, "loadService(\"" + mt[1].str() + "\", \"marshalling\")"),
                index_of(ops, mt[1].str() + ".marshalling.updateProperties"));
    }
  }
  std::vector<std::string> components{"itasc_supervisor", "application_supervisor", m->solver.name};
  for (const auto& r : m->robots) components.push_back(r.name);
  for (const auto& o : m->objects) components.push_back(o.name);
  for (const auto& g : m->setpoint_generators) components.push_back(g.name);
  for (const auto& t : m->tasks) {
    if (t.vkc) components.push_back("VKC_" + t.name);
    components.push_back("CC_" + t.name);
  }
  for (const std::string& c : components) {
    EXPECT_EQ(updated[c], 1) << c;
    EXPECT_TRUE(ops.components.count(c)) << c;
  }
  EXPECT_EQ(updated.size(), components.size());
  // Lua supervisors: script, configure, then properties ([D6]).
  for (const char* s : {"itasc_supervisor", "application_supervisor"}) {
    EXPECT_LT(index_of(ops, std::string(s) + ".exec_file("),
              index_of(ops, std::string(s) + ".configure()"));
    EXPECT_LT(index_of(ops, std::string(s) + ".configure()"),
              index_of(ops, std::string(s) + ".marshalling.updateProperties"));
  }

  // The Scene: robots -> object frames -> VKCs -> CCs -> solver, each once.
  std::vector<std::string> calls;
  for (const std::string& l : ops.statements) {
    if (l.starts_with("Scene.add")) calls.push_back(l);
  }
  auto rank = [](const std::string& l) {
    for (int i = 0; const char* op : {"addRobot(", "addObjectFrame(", "addVirtualKinematicChain(",
                                      "addConstraintController(", "addSolver("}) {
      if (l.starts_with(std::string("Scene.") + op)) return i;
      ++i;
    }
    return -1;
  };
  EXPECT_TRUE(std::is_sorted(calls.begin(), calls.end(),
                             [&](const auto& a, const auto& b) { return rank(a) < rank(b); }));
  for (const auto& r : m->robots) {
    EXPECT_EQ(std::count_if(calls.begin(), calls.end(),
                            [&](const std::string& l) {
                              return l.starts_with("Scene.addRobot(\"" + r.name + "\", KDL.Frame(");
                            }),
              1)
        << r.name;
  }
  for (const model::Task& t : m->tasks) {
    const model::TaskSetting& s = m->task_settings[t.setting];
    const auto cc = std::find_if(calls.begin(), calls.end(), [&](const std::string& l) {
      return l.starts_with("Scene.addConstraintController(\"CC_" + t.name + "\"");
    });
    ASSERT_NE(cc, calls.end()) << t.name;
    EXPECT_TRUE(cc->ends_with(", " + std::to_string(s.priority) + ")")) << *cc;
    if (t.vkc) {
      EXPECT_NE(cc->find("\"VKC_" + t.name + "\""), std::string::npos) << *cc;
      const std::string vkc = "Scene.addVirtualKinematicChain(\"VKC_" + t.name + "\", \"" +
                              s.o1->entity.name + "_" + s.o1->frame + "\", \"" + s.o2->entity.name +
                              "_" + s.o2->frame + "\")";
      EXPECT_EQ(std::count(calls.begin(), calls.end(), vkc), 1) << vkc;
    }
  }
  EXPECT_EQ(calls.back(), "Scene.addSolver(\"" + m->solver.name + "\")");
  // Start order ([D8]): tasks, iTaSC, application, then the timer fires.
  EXPECT_LT(index_of(ops, "Timer.start()"), index_of(ops, "pull_drawer_handle_supervisor.start()"));
  EXPECT_LT(index_of(ops, "keep_joint_config_supervisor.start()"),
            index_of(ops, "itasc_supervisor.start()"));
  EXPECT_LT(index_of(ops, "itasc_supervisor.start()"),
            index_of(ops, "application_supervisor.start()"));
  EXPECT_EQ(ops.statements.back(),
            "Timer.startTimer(application_supervisor.application_timer_id, 0.001)");
}

// The rttlua form, rewritten into .ops syntax, is the .ops form line for line.
TEST(OrocosTarget, RttluaFormSaysWhatTheOpsFormSays) {
  const Output out = generated();
  const Ops ops = parse_ops(out.find("deploy.ops")->text);
  std::vector<std::string> from_lua;
  auto replace_all = [](std::string s, const std::string& a, const std::string& b) {
    for (std::size_t p = s.find(a); p != std::string::npos; p = s.find(a, p + b.size()))
      s.replace(p, a.size(), b);
    return s;
  };
  static const std::regex peer_call(R"re(^(\w+):(\w+)\()re");
  static const std::regex frame(R"re(frame\(\{([^}]*)\}, \{([^}]*)\}\))re");
  static const std::regex var(R"re(^local (\w+) = rtt\.Variable\("ConnPolicy"\)$)re");
  bool body = false;
  for (std::string l : lines(out.find("deploy.lua")->text)) {
    if (l.starts_with("local pkg")) {
      body = true;
      continue;
    }
    if (!body || l.empty() || l.starts_with("--") || l.starts_with("local function") ||
        l.starts_with("  ") || l == "end" || l.find("= depl:getPeer(") != std::string::npos) {
      continue;
    }
    if (l.starts_with("dofile(pkg .. ")) {
      from_lua.push_back("loadService(\"Deployer\", \"Lua\")");
      l = "Lua.exec_file(" + l.substr(7);
    }
    l = std::regex_replace(l, var, "var ConnPolicy $1");
    l = replace_all(l, "rttros.find_rospack(", "rospack.find(");
    l = replace_all(l, "pkg .. ", "rospack.find(\"drawer_opening\") + ");
    l = replace_all(l, ") .. ", ") + ");
    l = replace_all(l, ":provides(\"marshalling\"):", ".marshalling.");
    l = replace_all(l, ":getProperty(\"application_timer_id\"):get()", ".application_timer_id");
    l = replace_all(l, "rtt.globals.ORO_SCHED_RT", "ORO_SCHED_RT");
    l = std::regex_replace(l, frame, "KDL.Frame(KDL.Rotation($1), KDL.Vector($2))");
    if (l.starts_with("depl:")) l = l.substr(5);
    l = std::regex_replace(l, peer_call, "$1.$2(");
    l = std::regex_replace(l, peer_call, "$1.$2(");  // Timer:startTimer(sup:getProperty ...
    from_lua.push_back(l);
  }
  ASSERT_EQ(from_lua.size(), ops.statements.size());
  for (std::size_t i = 0; i < from_lua.size(); ++i) EXPECT_EQ(from_lua[i], ops.statements[i]) << i;
}

// Every generated .cpf, read by our reader and checked against its type, gives exactly the
// properties the model gives (what itasc run deploys); the supervisors' tables list the model.
TEST(OrocosTarget, PropertyFilesReadBackToTheModelsProperties) {
  Diagnostics diags;
  const auto m = load_verified(kDrawer, diags);
  ASSERT_TRUE(m);
  const auto d = read_deployment(*m, diags);
  ASSERT_TRUE(d) << render(diags);
  const Output out = generated();
  int checked = 0;
  auto check = [&](const ComponentFacts& c, const std::string& component,
                   const runtime::SizeContext& sizes) {
    SCOPED_TRACE(component);
    const File* f = out.find("cpf/" + component + ".cpf");
    ASSERT_NE(f, nullptr);
    Diagnostics local;
    const auto src = runtime::parse_cpf(f->text, f->path, c.path, local);
    ASSERT_TRUE(src) << render(local);
    const runtime::Config back =
        runtime::check_config(c.specs, std::span(&*src, 1), sizes, c.type, c.path, local);
    EXPECT_TRUE(local.empty()) << render(local);
    ASSERT_EQ(back.values.size(), c.config.values.size());
    for (std::size_t i = 0; i < back.values.size(); ++i) {
      const runtime::ConfigValue &a = back.values[i], &b = c.config.values[i];
      SCOPED_TRACE(b.name);
      EXPECT_EQ(a.name, b.name);
      EXPECT_EQ(a.given, b.given);
      EXPECT_EQ(a.real, b.real);
      EXPECT_EQ(a.integer, b.integer);
      EXPECT_EQ(a.boolean, b.boolean);
      EXPECT_EQ(a.text, b.text);
      EXPECT_EQ(a.reals, b.reals);
      EXPECT_EQ(a.texts, b.texts);
    }
    ++checked;
  };
  for (const auto* list : {&d->robots, &d->objects}) {
    for (const EntityFacts& e : *list) {
      runtime::SizeContext s;
      s.set("n_joints", static_cast<int>(e.joints.size()));
      check(e.component, e.component.name, s);
    }
  }
  for (std::size_t i = 0; i < d->tasks.size(); ++i) {
    runtime::SizeContext s;
    s.set("n_outputs", d->tasks[i].outputs);
    if (d->tasks[i].vkc) check(*d->tasks[i].vkc, "VKC_" + m->tasks[i].name, {});
    check(d->tasks[i].cc, "CC_" + m->tasks[i].name, s);
  }
  check(d->solver, m->solver.name, {});
  for (std::size_t i = 0; i < d->generators.size(); ++i) {
    runtime::SizeContext s;
    s.set("n_outputs", d->tasks[m->setpoint_generators[i].task.index].outputs);
    check(d->generators[i], m->setpoint_generators[i].name, s);
  }
  EXPECT_EQ(checked, 2 + 6 + 1 + 3);

  // The tables ([S1], [S2]).
  auto table = [&](const std::string& file, const std::string& name) {
    tinyxml2::XMLDocument doc;
    EXPECT_EQ(doc.Parse(out.find(file)->text.c_str()), tinyxml2::XML_SUCCESS);
    std::vector<std::string> v;
    for (auto* s = doc.RootElement()->FirstChildElement("struct"); s;
         s = s->NextSiblingElement("struct")) {
      if (std::string_view(s->Attribute("name")) != name) continue;
      EXPECT_STREQ(s->Attribute("type"), "string[]");
      for (auto* e = s->FirstChildElement("simple"); e; e = e->NextSiblingElement("simple")) {
        v.emplace_back(e->FirstChildElement("value")->GetText());
      }
    }
    return v;
  };
  std::vector<std::string> robots, tasks, generators;
  for (const auto& r : m->robots) robots.push_back(r.name);
  for (const auto& o : m->objects) robots.push_back(o.name);
  for (const auto& t : m->tasks) tasks.push_back("CC_" + t.name);
  for (const auto& g : m->setpoint_generators) generators.push_back(g.name);
  EXPECT_EQ(table("cpf/itasc_supervisor.cpf", "robotTable"), robots);
  EXPECT_EQ(table("cpf/itasc_supervisor.cpf", "taskTable"), tasks);
  EXPECT_EQ(table("cpf/itasc_supervisor.cpf", "solverTable"),
            std::vector<std::string>{m->solver.name});
  EXPECT_EQ(table("cpf/application_supervisor.cpf", "setpointGeneratorTable"), generators);
  EXPECT_EQ(table("cpf/application_supervisor.cpf", "driverTable"),
            std::vector<std::string>{"pr2_driver"});

  // The statecharts, shipped as written.
  for (const model::LevelBase* l : {static_cast<const model::LevelBase*>(&m->application),
                                static_cast<const model::LevelBase*>(&m->itasc)}) {
    const File* f = out.find("scripts/" + fs::path(l->fsm->file).filename().string());
    ASSERT_NE(f, nullptr);
    EXPECT_EQ(f->text, *read_file(l->fsm->file));
  }
}

// Renaming a task (in tasks.lua, its TaskSetting and its generator) changes exactly the lines
// that name it, and the files named after it.
TEST(OrocosTarget, RenamedTaskChangesExactlyTheLinesThatNameIt) {
  TempDir tmp;
  const fs::path app = tmp.path() / "open_drawer";
  fs::copy("examples/02_open_drawer", app, fs::copy_options::recursive);
  const std::string from = "keep_joint_config", to = "keep_posture";
  auto rename = [&](std::string s) {
    for (std::size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size())) {
      s.replace(p, from.size(), to);
    }
    return s;
  };
  int edited = 0;
  for (const auto& e : fs::directory_iterator(app)) {
    if (e.path().extension() != ".lua") continue;
    const std::string text = slurp(e.path());
    if (rename(text) != text) {
      write(e.path(), rename(text));
      ++edited;
    }
  }
  EXPECT_EQ(edited, 4);  // tasks.lua, itasc.lua, app.lua, a comment in jnt_config_supervisor.lua
  const Output before = generated(), after = generated((app / "app.lua").string());
  ASSERT_EQ(before.files.size(), after.files.size());
  int changed = 0;
  for (std::size_t i = 0; i < before.files.size(); ++i) {
    const File &a = before.files[i], &b = after.files[i];
    EXPECT_EQ(rename(a.path), b.path);
    const auto la = lines(a.text), lb = lines(b.text);
    ASSERT_EQ(la.size(), lb.size()) << a.path;
    for (std::size_t k = 0; k < la.size(); ++k) {
      EXPECT_EQ(rename(la[k]), lb[k]) << a.path << ":" << k + 1;
      changed += la[k] != lb[k];
    }
  }
  // deploy.ops: load, activity, 2 peers, exec+configure, 2 properties, CC, 6 events, start (and
  // the same in deploy.lua), the task table, the weights, the CC file's header and a comment.
  EXPECT_GT(changed, 30);
}

}  // namespace
}  // namespace itasc::codegen::testing
