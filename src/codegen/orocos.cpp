// --target orocos: the deployment the original iTaSC ran on (Orocos RTT 2 with the itasc_core
// components, rFSM supervisors, ROS 1). What is known of it, and so what this file writes, is
// set out in docs/orocos.md; the tags in the generated comments ([D1], [S3], ...) are the
// sections of that document each statement follows. Both script forms (Deployer `.ops` and
// `rttlua`) are rendered from one list of statements, so they say the same thing.
#include <algorithm>
#include <set>
#include <sstream>

#include "common.hpp"
#include "itasc/core/source.hpp"
#include "itasc/runtime/registry.hpp"

namespace itasc::codegen::detail {

namespace {

using runtime::ConfigValue;
using runtime::ValueType;

// ---------------------------------------------------------------------------------------------
// Property files.

std::string cpf_scalar_type(ValueType t) {
  switch (t) {
    case ValueType::Real:
    case ValueType::RealArray:
    case ValueType::RealMap:
      return "double";
    case ValueType::Integer:
    case ValueType::IntegerArray:
      return "long";
    case ValueType::Count:
      return "ulong";
    case ValueType::Boolean:
      return "bool";
    case ValueType::Text:
    case ValueType::TextArray:
      return "string";
  }
  return "string";
}

// RTT 2's type names of the sequences ("array" is std::vector<double>).
std::string cpf_sequence_type(ValueType t) {
  return t == ValueType::RealArray ? "array" : t == ValueType::IntegerArray ? "ints" : "strings";
}

void simple(std::ostringstream& o, const std::string& pad, const std::string& name,
            const std::string& type, const std::string& value, const std::string& doc = {}) {
  o << pad << "<simple name=\"" << xml_escape(name) << "\" type=\"" << type << "\">";
  if (!doc.empty()) o << "<description>" << xml_escape(doc) << "</description>";
  o << "<value>" << xml_escape(value) << "</value></simple>\n";
}

std::string scalar_text(const ConfigValue& v) {
  switch (v.type) {
    case ValueType::Real:
      return number(v.real);
    case ValueType::Integer:
    case ValueType::Count:
      return std::to_string(v.integer);
    case ValueType::Boolean:
      return v.boolean ? "1" : "0";
    default:
      return v.text;
  }
}

// The properties the model gives a component (its .cpf files and inline tables, merged), as one
// Orocos property file. Defaults the model does not write stay the component's own.
std::string component_cpf(const ComponentFacts& c, const std::string& header) {
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<!DOCTYPE properties SYSTEM \"cpf.dtd\">\n"
    << "<!-- " << header << " -->\n<properties>\n";
  for (const runtime::PropertySpec& s : c.specs) {
    const ConfigValue* v = c.config.find(s.name);
    if (v == nullptr || !v->given) continue;
    if (s.type == ValueType::RealMap) {
      o << "  <struct name=\"" << xml_escape(s.name) << "\" type=\"" << xml_escape(s.name) << "\">";
      o << "<description>" << xml_escape(s.doc) << "</description>\n";
      for (std::size_t i = 0; i < v->texts.size(); ++i) {
        simple(o, "    ", v->texts[i], "double", number(v->reals[i]));
      }
      o << "  </struct>\n";
    } else if (runtime::is_array(s.type)) {
      o << "  <struct name=\"" << xml_escape(s.name) << "\" type=\"" << cpf_sequence_type(s.type)
        << "\"><description>" << xml_escape(s.doc) << "</description>\n";
      const std::size_t n = s.type == ValueType::TextArray ? v->texts.size() : v->reals.size();
      for (std::size_t i = 0; i < n; ++i) {
        const std::string value = s.type == ValueType::TextArray ? v->texts[i]
                                  : s.type == ValueType::RealArray
                                      ? number(v->reals[i])
                                      : std::to_string(static_cast<long long>(v->reals[i]));
        simple(o, "    ", "Element" + std::to_string(i), cpf_scalar_type(s.type), value);
      }
      o << "  </struct>\n";
    } else {
      simple(o, "  ", s.name, cpf_scalar_type(s.type), scalar_text(*v), s.doc);
    }
  }
  o << "</properties>\n";
  return o.str();
}

// A LuaComponent supervisor's properties: plain values and string tables ([S1], [S2]).
struct SupervisorProperty {
  std::string name;
  std::string type;  // "int", "string" or "string[]"
  std::vector<std::string> values;
};

std::string supervisor_cpf(const std::vector<SupervisorProperty>& props,
                           const std::string& header) {
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<!DOCTYPE properties SYSTEM \"cpf.dtd\">\n"
    << "<!-- " << header << " -->\n<properties>\n";
  for (const SupervisorProperty& p : props) {
    if (p.type == "string[]") {
      o << "  <struct name=\"" << p.name << "\" type=\"string[]\">\n";
      for (std::size_t i = 0; i < p.values.size(); ++i) {
        simple(o, "    ", "Element" + std::to_string(i), "string", p.values[i]);
      }
      o << "  </struct>\n";
    } else {
      simple(o, "  ", p.name, p.type == "int" ? "long" : p.type, p.values.at(0));
    }
  }
  o << "</properties>\n";
  return o.str();
}

// ---------------------------------------------------------------------------------------------
// The deployment script, as statements rendered to .ops and to rttlua.

struct Arg {
  enum class Kind { Text, Number, Frame } kind = Kind::Text;
  std::string text;
  double number = 0.0;
  std::array<double, 9> rotation{};
  std::array<double, 3> position{};
};
Arg text(std::string s) { return {Arg::Kind::Text, std::move(s), 0.0, {}, {}}; }
Arg num(double v) { return {Arg::Kind::Number, {}, v, {}, {}}; }
Arg frame(const model::ScenePlacement& s) {
  return {Arg::Kind::Frame, {}, 0.0, s.rotation, s.position};
}

struct Statement {
  enum class Kind {
    Comment,
    Blank,
    Import,
    Load,
    Activity,
    Peers,
    ExecFile,
    Configure,
    LoadService,
    UpdateProperties,
    RunLua,
    Policy,
    Connect,
    Stream,
    Call,
    Start,
    StartTimer,
  } kind = Kind::Comment;
  std::string a, b, c;  // meaning per kind, see the renderers
  std::vector<Arg> args;
};

class Script {
 public:
  explicit Script(std::string package) : package_(std::move(package)) {}
  void comment(std::string s) { add({Statement::Kind::Comment, std::move(s), {}, {}, {}}); }
  void blank() { add({Statement::Kind::Blank, {}, {}, {}, {}}); }
  void import(std::string pkg) { add({Statement::Kind::Import, std::move(pkg), {}, {}, {}}); }
  void load(std::string name, std::string type) {
    add({Statement::Kind::Load, std::move(name), std::move(type), {}, {}});
  }
  void activity(std::string name, double period, int priority) {
    add({Statement::Kind::Activity, std::move(name), std::to_string(priority), {}, {num(period)}});
  }
  void peers(std::string x, std::string y) {
    add({Statement::Kind::Peers, std::move(x), std::move(y), {}, {}});
  }
  // A file of ROS package `pkg`: `rospack.find(pkg) + "/" + relative`.
  void exec_file(std::string comp, std::string pkg, std::string relative) {
    add({Statement::Kind::ExecFile, std::move(comp), std::move(relative), std::move(pkg), {}});
  }
  // A Lua file of this package run by the Deployer itself (its Lua service).
  void run_lua(std::string relative) {
    add({Statement::Kind::RunLua, std::move(relative), {}, {}, {}});
  }
  void configure(std::string comp) {
    add({Statement::Kind::Configure, std::move(comp), {}, {}, {}});
  }
  void load_service(std::string comp, std::string service) {
    add({Statement::Kind::LoadService, std::move(comp), std::move(service), {}, {}});
  }
  void update_properties(std::string comp, std::string relative) {
    add({Statement::Kind::UpdateProperties, std::move(comp), std::move(relative), {}, {}});
  }
  // A connection policy variable: type (0 data, 1 buffer), size, lock_policy (-1: unset).
  void policy(std::string name, int type, int size, int lock) {
    add({Statement::Kind::Policy, std::move(name), {}, {}, {num(type), num(size), num(lock)}});
  }
  void connect(std::string from, std::string to, std::string policy) {
    add({Statement::Kind::Connect, std::move(from), std::move(to), std::move(policy), {}});
  }
  void stream(std::string port, std::string topic) {
    add({Statement::Kind::Stream, std::move(port), std::move(topic), {}, {}});
  }
  void call(std::string comp, std::string op, std::vector<Arg> args) {
    add({Statement::Kind::Call, std::move(comp), std::move(op), {}, std::move(args)});
  }
  void start(std::string comp) { add({Statement::Kind::Start, std::move(comp), {}, {}, {}}); }
  void start_timer(std::string supervisor, double period) {
    add({Statement::Kind::StartTimer, std::move(supervisor), {}, {}, {num(period)}});
  }

  std::string ops(const std::string& header) const;
  std::string lua(const std::string& header) const;

 private:
  void add(Statement s) { statements_.push_back(std::move(s)); }
  std::string package_;
  std::vector<Statement> statements_;
};

std::string ops_arg(const Arg& a) {
  switch (a.kind) {
    case Arg::Kind::Text:
      return "\"" + a.text + "\"";
    case Arg::Kind::Number:
      return number(a.number);
    case Arg::Kind::Frame: {
      std::string r = "KDL.Frame(KDL.Rotation(";
      for (std::size_t i = 0; i < 9; ++i) r += (i ? ", " : "") + number(a.rotation[i]);
      r += "), KDL.Vector(";
      for (std::size_t i = 0; i < 3; ++i) r += (i ? ", " : "") + number(a.position[i]);
      return r + "))";
    }
  }
  return {};
}

std::string Script::ops(const std::string& header) const {
  std::ostringstream o;
  o << "# " << header << "\n# Run: rosrun ocl deployer-gnulinux -linfo -s deploy.ops\n";
  bool ros_policy = false;
  for (const Statement& s : statements_) {
    using K = Statement::Kind;
    const std::string find = "rospack.find(\"" + package_ + "\") + \"/";
    switch (s.kind) {
      case K::Comment:
        o << "# " << s.a << '\n';
        break;
      case K::Blank:
        o << '\n';
        break;
      case K::Import:
        o << "import(\"" << s.a << "\")\n";
        break;
      case K::Load:
        o << "loadComponent(\"" << s.a << "\", \"" << s.b << "\")\n";
        break;
      case K::Activity:
        o << "setActivity(\"" << s.a << "\", " << number(s.args[0].number) << ", " << s.b
          << ", ORO_SCHED_RT)\n";
        break;
      case K::Peers:
        o << "connectPeers(\"" << s.a << "\", \"" << s.b << "\")\n";
        break;
      case K::ExecFile:
        o << s.a << ".exec_file(rospack.find(\"" << s.c << "\") + \"/" << s.b << "\")\n";
        break;
      case K::RunLua:
        o << "loadService(\"Deployer\", \"Lua\")\nLua.exec_file(" << find << s.a << "\")\n";
        break;
      case K::Configure:
        o << s.a << ".configure()\n";
        break;
      case K::LoadService:
        o << "loadService(\"" << s.a << "\", \"" << s.b << "\")\n";
        break;
      case K::UpdateProperties:
        o << s.a << ".marshalling.updateProperties(" << find << s.b << "\")\n";
        break;
      case K::Policy:
        o << "var ConnPolicy " << s.a << '\n';
        if (s.args[0].number != 0) o << s.a << ".type = " << number(s.args[0].number) << '\n';
        if (s.args[1].number > 0) o << s.a << ".size = " << number(s.args[1].number) << '\n';
        if (s.args[2].number >= 0)
          o << s.a << ".lock_policy = " << number(s.args[2].number) << '\n';
        break;
      case K::Connect:
        o << "connect(\"" << s.a << "\", \"" << s.b << "\", " << s.c << ")\n";
        break;
      case K::Stream:
        if (!ros_policy) {
          o << "var ConnPolicy roscp\nroscp.transport = 3\n";
          ros_policy = true;
        }
        o << "roscp.name_id = \"" << s.b << "\"\nstream(\"" << s.a << "\", roscp)\n";
        break;
      case K::Call: {
        o << s.a << '.' << s.b << '(';
        for (std::size_t i = 0; i < s.args.size(); ++i) o << (i ? ", " : "") << ops_arg(s.args[i]);
        o << ")\n";
        break;
      }
      case K::Start:
        o << s.a << ".start()\n";
        break;
      case K::StartTimer:
        o << "Timer.startTimer(" << s.a << ".application_timer_id, " << number(s.args[0].number)
          << ")\n";
        break;
    }
  }
  return o.str();
}

std::string Script::lua(const std::string& header) const {
  std::ostringstream o;
  o << "-- " << header << "\n-- Run: rosrun ocl rttlua-gnulinux -i deploy.lua\n"
    << "require \"rttlib\"\nrequire \"rttros\"\n\n"
    << "local tc = rtt.getTC()\nlocal depl = tc:getPeer(\"Deployer\")\n"
    << "local pkg = rttros.find_rospack(\"" << package_ << "\")\n"
    << "local function frame(r, p)\n"
    << "  local f = rtt.Variable(\"KDL.Frame\")\n"
    << "  f.M.X_x, f.M.Y_x, f.M.Z_x = r[1], r[2], r[3]\n"
    << "  f.M.X_y, f.M.Y_y, f.M.Z_y = r[4], r[5], r[6]\n"
    << "  f.M.X_z, f.M.Y_z, f.M.Z_z = r[7], r[8], r[9]\n"
    << "  f.p.X, f.p.Y, f.p.Z = p[1], p[2], p[3]\n"
    << "  return f\nend\n";
  bool ros_policy = false;
  std::set<std::string> declared;  // components fetched as locals
  auto peer = [&](const std::string& comp) {
    const std::string var = identifier(comp);
    if (declared.insert(var).second)
      o << "local " << var << " = depl:getPeer(\"" << comp << "\")\n";
    return var;
  };
  for (const Statement& s : statements_) {
    using K = Statement::Kind;
    switch (s.kind) {
      case K::Comment:
        o << "-- " << s.a << '\n';
        break;
      case K::Blank:
        o << '\n';
        break;
      case K::Import:
        o << "depl:import(\"" << s.a << "\")\n";
        break;
      case K::Load:
        o << "depl:loadComponent(\"" << s.a << "\", \"" << s.b << "\")\n";
        break;
      case K::Activity:
        o << "depl:setActivity(\"" << s.a << "\", " << number(s.args[0].number) << ", " << s.b
          << ", rtt.globals.ORO_SCHED_RT)\n";
        break;
      case K::Peers:
        o << "depl:connectPeers(\"" << s.a << "\", \"" << s.b << "\")\n";
        break;
      case K::ExecFile:
        o << peer(s.a) << ":exec_file(rttros.find_rospack(\"" << s.c << "\") .. \"/" << s.b
          << "\")\n";
        break;
      case K::RunLua:
        o << "dofile(pkg .. \"/" << s.a << "\")\n";
        break;
      case K::Configure:
        o << peer(s.a) << ":configure()\n";
        break;
      case K::LoadService:
        o << "depl:loadService(\"" << s.a << "\", \"" << s.b << "\")\n";
        break;
      case K::UpdateProperties:
        o << peer(s.a) << ":provides(\"marshalling\"):updateProperties(pkg .. \"/" << s.b
          << "\")\n";
        break;
      case K::Policy:
        o << "local " << s.a << " = rtt.Variable(\"ConnPolicy\")\n";
        if (s.args[0].number != 0) o << s.a << ".type = " << number(s.args[0].number) << '\n';
        if (s.args[1].number > 0) o << s.a << ".size = " << number(s.args[1].number) << '\n';
        if (s.args[2].number >= 0)
          o << s.a << ".lock_policy = " << number(s.args[2].number) << '\n';
        break;
      case K::Connect:
        o << "depl:connect(\"" << s.a << "\", \"" << s.b << "\", " << s.c << ")\n";
        break;
      case K::Stream:
        if (!ros_policy) {
          o << "local roscp = rtt.Variable(\"ConnPolicy\")\nroscp.transport = 3\n";
          ros_policy = true;
        }
        o << "roscp.name_id = \"" << s.b << "\"\ndepl:stream(\"" << s.a << "\", roscp)\n";
        break;
      case K::Call: {
        o << peer(s.a) << ':' << s.b << '(';
        for (std::size_t i = 0; i < s.args.size(); ++i) {
          const Arg& a = s.args[i];
          o << (i ? ", " : "");
          if (a.kind == Arg::Kind::Frame) {
            o << "frame({";
            for (std::size_t k = 0; k < 9; ++k) o << (k ? ", " : "") << number(a.rotation[k]);
            o << "}, {";
            for (std::size_t k = 0; k < 3; ++k) o << (k ? ", " : "") << number(a.position[k]);
            o << "})";
          } else {
            o << ops_arg(a);
          }
        }
        o << ")\n";
        break;
      }
      case K::Start:
        o << peer(s.a) << ":start()\n";
        break;
      case K::StartTimer:
        o << peer("Timer") << ":startTimer(" << peer(s.a)
          << ":getProperty(\"application_timer_id\"):get(), " << number(s.args[0].number) << ")\n";
        break;
    }
  }
  return o.str();
}

// ---------------------------------------------------------------------------------------------
// Drivers the original had, by robot type ([R1]): the PR2's pr2connect.

struct KnownDriver {
  std::string_view robot_type;
  std::string_view type;
  std::string_view package;
};
constexpr KnownDriver kKnownDrivers[] = {{"iTaSC::pr2Robot", "iTaSC::pr2connect", "itasc_pr2"}};

const KnownDriver* known_driver(std::string_view robot_type) {
  for (const KnownDriver& k : kKnownDrivers) {
    if (k.robot_type == robot_type) return &k;
  }
  return nullptr;
}

// "r_shoulder_pan_joint" -> "r_shoulder_pan": the PR2 driver's port and topic stem ([R1]).
std::string joint_stem(const std::string& joint) {
  constexpr std::string_view suffix = "_joint";
  return joint.ends_with(suffix) ? joint.substr(0, joint.size() - suffix.size()) : joint;
}

std::string frame_name(const std::string& entity, const std::string& frame) {
  return identifier(entity + "_" + frame);
}

void add_unique(std::vector<std::string>& v, std::string s) {
  if (std::find(v.begin(), v.end(), s) == v.end()) v.push_back(std::move(s));
}

// Files a statechart pulls in with rfsm.library("name"), shipped beside it.
std::vector<std::string> libraries_of(const std::string& text) {
  std::vector<std::string> out;
  const std::string key = "rfsm.library(";
  for (std::size_t p = text.find(key); p != std::string::npos; p = text.find(key, p + 1)) {
    std::size_t q = p + key.size();
    while (q < text.size() && text[q] == ' ') ++q;
    if (q >= text.size() || (text[q] != '"' && text[q] != '\'')) continue;
    const char quote = text[q];
    const std::size_t end = text.find(quote, q + 1);
    if (end == std::string::npos) continue;
    add_unique(out, text.substr(q + 1, end - q - 1));
  }
  return out;
}

}  // namespace

Output generate_orocos(const model::Model& m, const Deployment& d, const Options& options,
                       Diagnostics& diags) {
  Output out;
  const std::string package = identifier(m.application.name);
  const std::string source = base_name(options.model_label.empty() ? m.file : options.model_label);
  const std::string header = "Generated by itasc generate --target orocos from " + source +
                             " (application " + m.application.name + "); see docs/orocos.md";

  // Statechart files, shipped in scripts/ with the library files they use.
  auto ship = [&](const std::string& file, const model::Origin& origin) -> std::string {
    const std::string name = "scripts/" + base_name(file);
    if (out.find(name)) return name;
    const auto text = read_file(file);
    if (!text) {
      diags.error(origin.path, "cannot read statechart file " + file, origin.where);
      return name;
    }
    out.files.push_back({name, *text});
    for (const std::string& lib : libraries_of(*text)) {
      const std::string local = parent_dir(file) + "/" + lib;
      const std::string path = read_file(local) ? local : data_dir() + "/fsm/" + lib;
      if (out.find("scripts/" + base_name(lib))) continue;
      if (const auto lt = read_file(path)) out.files.push_back({"scripts/" + base_name(lib), *lt});
    }
    return name;
  };
  std::string app_fsm, itasc_fsm;
  if (m.application.fsm) app_fsm = ship(m.application.fsm->file, m.application.fsm->origin);
  if (m.itasc.fsm) itasc_fsm = ship(m.itasc.fsm->file, m.itasc.fsm->origin);
  for (const model::Task& t : m.tasks) {
    if (t.fsm) ship(t.fsm->file, t.fsm->origin);
  }

  // Packages to import ([D1]): the framework's, then every package the model names.
  std::vector<std::string> imports{"ocl", "kdl_typekit", "rtt_rosnode", "itasc_core"};
  auto model_package = [&](const std::string& p) {
    if (!p.empty()) add_unique(imports, p);
  };
  for (const model::Robot& r : m.robots) model_package(r.package);
  for (const model::Object& o : m.objects) model_package(o.package);
  for (const model::Task& t : m.tasks) {
    if (t.vkc) model_package(t.vkc->package);
    model_package(t.cc.package);
  }
  model_package(m.solver.package);
  for (const model::SetpointGenerator& g : m.setpoint_generators) model_package(g.package);
  for (const model::Robot& r : m.robots) {
    if (const KnownDriver* k = known_driver(r.type)) {
      bool driven = false;
      for (const model::Driver& dr : m.drivers) driven |= dr.robot.name == r.name;
      if (driven) model_package(std::string(k->package));
    }
  }

  // Names ([D3]).
  auto vkc = [](const model::Task& t) { return "VKC_" + t.name; };
  auto cc = [](const model::Task& t) { return "CC_" + t.name; };
  auto supervisor = [](const model::Task& t) { return t.name + "_supervisor"; };

  Script s(package);
  s.comment("[D1] typekits and component libraries");
  for (const std::string& p : imports) s.import(p);
  s.blank();
  s.comment("[D2] components: the framework's, then the model's robots, objects, tasks, solver,");
  s.comment("setpoint generators and drivers");
  s.load("Timer", "OCL::TimerComponent");
  s.load("event_firer", "OCL::LuaComponent");
  s.load("Scene", "iTaSC::Scene");
  s.load("application_supervisor", "OCL::LuaComponent");
  s.load("itasc_supervisor", "OCL::LuaComponent");
  for (const model::Task& t : m.tasks) s.load(supervisor(t), "OCL::LuaComponent");
  s.load(m.solver.name, m.solver.type);
  for (const model::Robot& r : m.robots) s.load(r.name, r.type);
  for (const model::Object& o : m.objects) s.load(o.name, o.type);
  for (const model::Task& t : m.tasks) {
    if (t.vkc) s.load(vkc(t), t.vkc->type);
    s.load(cc(t), t.cc.type);
  }
  for (const model::SetpointGenerator& g : m.setpoint_generators) s.load(g.name, g.type);
  std::vector<std::pair<const model::Driver*, const KnownDriver*>> drivers;
  for (std::size_t i = 0; i < m.drivers.size(); ++i) {
    const model::Driver& dr = m.drivers[i];
    const KnownDriver* k = known_driver(m.robots[dr.robot.index].type);
    const std::string model_type = i < d.drivers.size() ? d.drivers[i].type : dr.type;
    if (k == nullptr) {
      s.comment("driver " + dr.name + " (" + model_type +
                "): no Orocos driver is known for robot type " + m.robots[dr.robot.index].type +
                "; load yours here");
      continue;
    }
    s.comment("driver " + dr.name + ": the model's " + model_type +
              " is itasc's own; on Orocos the " + m.robots[dr.robot.index].type + " is driven by " +
              std::string(k->type) + " [R1]");
    s.load(dr.name, std::string(k->type));
    drivers.emplace_back(&dr, k);
  }
  s.blank();

  s.comment("[D4] activities: supervisors, Scene, Solver non-periodic (the timer triggers them)");
  s.activity("event_firer", 0.01, 98);
  s.activity("application_supervisor", 0.0, 99);
  s.activity("itasc_supervisor", 0.0, 99);
  for (const model::Task& t : m.tasks) s.activity(supervisor(t), 0.0, 99);
  s.activity("Scene", 0.0, 98);
  s.activity(m.solver.name, 0.0, 98);
  s.blank();

  s.comment("[D5] peers: who calls whom");
  s.peers("Scene", m.solver.name);
  for (const model::Robot& r : m.robots) s.peers("Scene", r.name);
  for (const model::Object& o : m.objects) s.peers("Scene", o.name);
  for (const model::Task& t : m.tasks) {
    if (t.vkc) s.peers("Scene", vkc(t));
    s.peers("Scene", cc(t));
  }
  s.peers("itasc_supervisor", "Scene");
  s.peers("itasc_supervisor", m.solver.name);
  for (const model::Robot& r : m.robots) s.peers("itasc_supervisor", r.name);
  for (const model::Object& o : m.objects) s.peers("itasc_supervisor", o.name);
  for (const model::Task& t : m.tasks) {
    s.peers("itasc_supervisor", supervisor(t));
    if (t.vkc) s.peers(supervisor(t), vkc(t));
    s.peers(supervisor(t), cc(t));
  }
  s.peers("application_supervisor", "itasc_supervisor");
  for (const model::SetpointGenerator& g : m.setpoint_generators)
    s.peers("application_supervisor", g.name);
  for (const auto& [dr, k] : drivers) s.peers("application_supervisor", dr->name);
  for (const auto& [dr, k] : drivers) s.peers(dr->name, m.robots[dr->robot.index].name);
  s.peers("event_firer", "application_supervisor");
  s.peers("event_firer", "itasc_supervisor");
  s.blank();

  // Supervisors: the Lua components run their script, are configured, then read their
  // properties ([D6], [S1], [S2]).
  std::vector<std::string> robot_table;
  for (const model::Robot& r : m.robots) robot_table.push_back(r.name);
  for (const model::Object& o : m.objects) robot_table.push_back(o.name);
  std::vector<std::string> task_table, generator_table, driver_table;
  for (const model::Task& t : m.tasks) task_table.push_back(cc(t));
  for (const model::SetpointGenerator& g : m.setpoint_generators) generator_table.push_back(g.name);
  for (const auto& [dr, k] : drivers) driver_table.push_back(dr->name);

  std::vector<SupervisorProperty> itasc_props{{"application_timer_id", "int", {"1"}},
                                              {"robotTable", "string[]", robot_table},
                                              {"taskTable", "string[]", task_table},
                                              {"solverTable", "string[]", {m.solver.name}},
                                              {"scene", "string", {"Scene"}}};
  if (!itasc_fsm.empty()) {
    itasc_props.push_back({"itasc_fsm_package", "string", {package}});
    itasc_props.push_back({"itasc_fsm", "string", {itasc_fsm}});
  }
  std::vector<SupervisorProperty> app_props{{"application_timer_id", "int", {"1"}},
                                            {"setpointGeneratorTable", "string[]", generator_table},
                                            {"driverTable", "string[]", driver_table},
                                            {"compositeTable", "string[]", {"ITASC"}}};
  if (!app_fsm.empty()) {
    app_props.push_back({"application_fsm_package", "string", {package}});
    app_props.push_back({"application_fsm", "string", {app_fsm}});
  }
  out.files.push_back({"cpf/itasc_supervisor.cpf", supervisor_cpf(itasc_props, header)});
  out.files.push_back({"cpf/application_supervisor.cpf", supervisor_cpf(app_props, header)});

  s.comment("[D6] supervisors: script, configure, then their properties (tables: [S1], [S2])");
  auto lua_component = [&](const std::string& name, const std::string& script,
                           const std::string& cpf) {
    s.exec_file(name, "itasc_core", script);
    s.configure(name);
    s.load_service(name, "marshalling");
    if (!cpf.empty()) s.update_properties(name, cpf);
  };
  lua_component("itasc_supervisor", "scripts/reduced_itasc_supervisor.lua",
                "cpf/itasc_supervisor.cpf");
  lua_component("application_supervisor", "scripts/reduced_application_supervisor.lua",
                "cpf/application_supervisor.cpf");
  for (const model::Task& t : m.tasks) {
    // The task package's own supervisor script [S3]; the model's task statechart is shipped
    // in scripts/ (the property that would point a task supervisor to it is not known).
    const std::string stem = t.cc.type.substr(t.cc.type.rfind(':') + 1);
    const std::string type = stem.starts_with("CC_") ? stem.substr(3) : stem;
    s.exec_file(supervisor(t), t.cc.package.empty() ? type : t.cc.package,
                "scripts/" + type + "_supervisor.lua");
    s.configure(supervisor(t));
  }
  s.blank();

  s.comment("[D7] every component's properties, as the model gives them (one file each)");
  auto cpf = [&](const ComponentFacts& c, const std::string& component) {
    const std::string file = "cpf/" + identifier(component) + ".cpf";
    out.files.push_back({file, component_cpf(c, header + "; " + c.path + " (" + c.type + ")")});
    s.load_service(component, "marshalling");
    s.update_properties(component, file);
  };
  for (const EntityFacts& e : d.robots) cpf(e.component, e.component.name);
  for (const EntityFacts& e : d.objects) cpf(e.component, e.component.name);
  for (std::size_t i = 0; i < m.tasks.size(); ++i) {
    if (d.tasks[i].vkc) cpf(*d.tasks[i].vkc, vkc(m.tasks[i]));
    cpf(d.tasks[i].cc, cc(m.tasks[i]));
  }
  cpf(d.solver, m.solver.name);
  for (const ComponentFacts& g : d.generators) cpf(g, g.name);
  for (const auto& [dr, k] : drivers) {
    s.comment(dr->name + ": the model's driver properties are itasc's simulation's; " +
              std::string(k->type) + " keeps its own");
  }
  s.blank();

  // Scene composition ([C1]): robots -> object frames -> VKCs -> CCs -> solver, in that order.
  s.comment("[C1] composing the Scene: robots, object frames, VKCs, CCs (priority), solver");
  for (const model::ScenePlacement& p : m.scene) {
    s.call("Scene", "addRobot", {text(m.entity_name(p.entity.kind, p.entity.index)), frame(p)});
  }
  std::vector<std::pair<std::string, std::string>> frames;  // (entity, frame)
  auto use_frame = [&](const std::string& entity, const std::string& f) {
    const auto key = std::make_pair(entity, f);
    if (std::find(frames.begin(), frames.end(), key) == frames.end()) frames.push_back(key);
  };
  for (const model::Task& t : m.tasks) {
    const model::TaskSetting& st = m.task_settings[t.setting];
    if (st.o1 && st.o2) {
      use_frame(st.o1->entity.name, st.o1->frame);
      use_frame(st.o2->entity.name, st.o2->frame);
    } else if (st.robot) {
      use_frame(st.robot->name, d.robots[st.robot->index].root_link);
    }
  }
  for (const auto& [entity, f] : frames) {
    s.call("Scene", "addObjectFrame", {text(frame_name(entity, f)), text(f), text(entity)});
  }
  for (const model::Task& t : m.tasks) {
    const model::TaskSetting& st = m.task_settings[t.setting];
    if (t.vkc && st.o1 && st.o2) {
      s.call("Scene", "addVirtualKinematicChain",
             {text(vkc(t)), text(frame_name(st.o1->entity.name, st.o1->frame)),
              text(frame_name(st.o2->entity.name, st.o2->frame))});
    }
  }
  for (const model::Task& t : m.tasks) {
    const model::TaskSetting& st = m.task_settings[t.setting];
    if (t.vkc && st.o1 && st.o2) {
      s.call("Scene", "addConstraintController",
             {text(cc(t)), text(frame_name(st.o1->entity.name, st.o1->frame)),
              text(frame_name(st.o2->entity.name, st.o2->frame)), text(vkc(t)), num(st.priority)});
    } else if (st.robot) {
      const std::string base = frame_name(st.robot->name, d.robots[st.robot->index].root_link);
      s.call("Scene", "addConstraintController",
             {text(cc(t)), text(base), text(base), text(""), num(st.priority)});
    }
  }
  s.call("Scene", "addSolver", {text(m.solver.name)});
  s.blank();

  // Task weights reach the Scene through <CC>_Wy_global ([C2]; unconnected it means 0, "off").
  std::ostringstream weights;
  weights << "-- " << header << "\n-- [C2] each task's weight on the Scene's <CC>_Wy_global input, "
          << "written once;\n-- unconnected the Scene reads 0 (the constraint switched off).\n"
          << "require \"rttlib\"\nlocal tc = rtt.getTC()\nlocal scene = tc:getPeer(\"Scene\")\n"
          << "local weights = {\n";
  for (const model::Task& t : m.tasks) {
    weights << "  {\"" << cc(t) << "\", " << number(m.task_settings[t.setting].weight) << "},\n";
  }
  weights << "}\nfor _, w in ipairs(weights) do\n"
          << "  local port = rtt.OutputPort(\"double\")\n"
          << "  tc:addPort(port, w[1] .. \"_weight\")\n"
          << "  port:connect(scene:getPort(w[1] .. \"_Wy_global\"))\n"
          << "  port:write(w[2])\nend\n";
  out.files.push_back({"scripts/task_weights.lua", weights.str()});
  s.comment("[C2] the task weights (TaskSetting.weight) on the Scene's <CC>_Wy_global ports");
  s.run_lua("scripts/task_weights.lua");
  s.blank();

  // Event connections between the levels, with the template's policies ([E1]).
  s.comment(
      "[E1] events between the levels; bufferedcp: BUFFER of 32, bufferedcp2: also lock-free");
  s.policy("cp", 0, 0, -1);
  s.policy("bufferedcp", 1, 32, -1);
  s.policy("bufferedcp2", 1, 32, 1);
  s.connect("application_supervisor.trigger", "Timer.timeout", "cp");
  s.connect("itasc_supervisor.trigger", "Timer.timeout", "cp");
  for (const char* kind : {"common", "priority"}) {
    s.connect(std::string("application_supervisor.application_") + kind + "_events_out",
              std::string("itasc_supervisor.itasc_") + kind + "_events_in", "bufferedcp");
    s.connect(std::string("itasc_supervisor.itasc_") + kind + "_events_out",
              std::string("application_supervisor.application_") + kind + "_events_in",
              "bufferedcp");
  }
  s.connect("application_supervisor.application_trigger_events_out",
            "itasc_supervisor.itasc_trigger_events_in", "cp");
  s.connect("itasc_supervisor.itasc_trigger_events_out",
            "application_supervisor.application_trigger_events_in", "cp");
  for (const model::Task& t : m.tasks) {
    const std::string sup = supervisor(t) + "." + t.name;
    s.connect(sup + "_common_events_out", "itasc_supervisor.itasc_common_events_in", "bufferedcp");
    s.connect("itasc_supervisor.itasc_common_events_out", sup + "_common_events_in", "bufferedcp");
    s.connect(sup + "_priority_events_out", "itasc_supervisor.itasc_priority_events_in", "cp");
    s.connect("itasc_supervisor.itasc_priority_events_out", sup + "_priority_events_in", "cp");
    s.connect(sup + "_trigger_events_out", "itasc_supervisor.itasc_trigger_events_in",
              "bufferedcp2");
    s.connect("itasc_supervisor.itasc_trigger_events_out", sup + "_trigger_events_in", "cp");
  }
  s.blank();

  s.comment("[G1] setpoint generators: their end-of-motion event to the application level");
  for (const model::SetpointGenerator& g : m.setpoint_generators) {
    if (g.type.ends_with("::nAxesGeneratorPos")) {
      s.connect(g.name + ".moveFinished", "application_supervisor.application_common_events_in",
                "bufferedcp");
    }
    s.comment(g.name + " feeds " + cc(m.tasks[g.task.index]) + ": the setpoint ports of " +
              m.tasks[g.task.index].cc.type + " are not known [G2]");
  }
  s.blank();

  for (const auto& [dr, k] : drivers) {
    const EntityFacts& robot = d.robots[dr->robot.index];
    const std::string r = robot.component.name, n = dr->name;
    s.comment("[R1] " + r + " <-> " + n + ", and " + n + "'s ROS topics");
    for (const auto& [rp, dp] :
         std::vector<std::pair<std::string, std::string>>{{"q_from_robot", "q_msr_std"},
                                                          {"qdot_to_robot", "qdot_in"},
                                                          {"joint_names", "joint_names"},
                                                          {"deltaqdot_in", "deltaqdot"},
                                                          {"base_frame", "base_frame"},
                                                          {"world_frame", "world_frame"}}) {
      s.connect(r + "." + rp, n + "." + dp, "cp");
    }
    s.stream(n + ".joint_state_from_robot", "/joint_states");
    for (const std::string& j : robot.joints) {
      s.stream(n + "." + joint_stem(j) + "_joint_qdot",
               "/" + joint_stem(j) + "_velocity_controller/command");
    }
    for (const std::string& j : robot.joints) {
      s.stream(n + "." + joint_stem(j) + "_joint_e",
               "/" + joint_stem(j) + "_velocity_controller/state");
    }
  }
  s.blank();

  // Start ([D8]): the timer, then tasks, the iTaSC level, the application; then the timer fires
  // at the model's control period.
  double period = 0.001;
  for (const ComponentFacts& dr : d.drivers) {
    if (dr.config.given("period")) period = dr.config.real("period");
  }
  s.comment(
      "[D8] start: timer, task supervisors, itasc_supervisor, application_supervisor; then the");
  s.comment("timer at the model's control period (" + number(period) + " s)");
  s.configure("Timer");
  s.start("Timer");
  for (const model::Task& t : m.tasks) s.start(supervisor(t));
  s.start("itasc_supervisor");
  s.start("application_supervisor");
  s.start_timer("application_supervisor", period);

  out.files.push_back({"deploy.ops", s.ops(header)});
  out.files.push_back({"deploy.lua", s.lua(header)});

  // The ROS (rosbuild) package manifest ([P1]).
  std::ostringstream manifest;
  manifest << "<!-- " << header << " -->\n<package>\n  <description brief=\""
           << xml_escape(m.application.name) << "\">Orocos deployment of "
           << xml_escape(m.application.name) << "</description>\n"
           << "  <author>itasc generate</author>\n  <license>same as " << xml_escape(source)
           << "</license>\n";
  for (const std::string& p : imports) manifest << "  <depend package=\"" << p << "\"/>\n";
  manifest << "</package>\n";
  out.files.push_back({"manifest.xml", manifest.str()});

  std::ostringstream readme;
  readme
      << header << ".\n\n"
      << "  deploy.ops     the Deployer script: rosrun ocl deployer-gnulinux -linfo -s deploy.ops\n"
      << "  deploy.lua     the same deployment for rttlua: rosrun ocl rttlua-gnulinux -i "
         "deploy.lua\n"
      << "  cpf/           one property file per component (the model's values), the supervisors' "
         "tables\n"
      << "  scripts/       the model's statecharts, task_weights.lua\n"
      << "  manifest.xml   the ROS package (rosbuild): its dependencies\n\n"
      << "Not verified: Orocos RTT is not part of Debian 12, so this deployment has not been run.\n"
      << "What is and is not known of the original is in docs/orocos.md of the itasc sources.\n";
  out.files.push_back({"README.txt", readme.str()});
  return out;
}

}  // namespace itasc::codegen::detail
