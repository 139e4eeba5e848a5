// --target cpp: a standalone program that runs the application with the model compiled in. The
// model::Model is written out as C++ that builds it field by field (no Lua, no model files, no
// verification at start-up: it was verified when it was generated); every component's config
// is one inline table holding exactly the properties the model gives it (its .cpf files and
// inline tables merged), so the engine deploys the same configuration as `itasc run`. The
// driver is built from its type's factory with its checked properties written out as values.
// The statecharts are copied beside the program; the robots' URDFs come from the installed
// package, or are copied when the model names its own.
#include <algorithm>
#include <sstream>

#include "common.hpp"
#include "itasc/core/source.hpp"
#include "itasc/kinematics/urdf_files.hpp"

namespace itasc::codegen::detail {

namespace {

using runtime::ConfigValue;
using runtime::ValueType;

std::string str(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      default:
        out += c;
    }
  }
  return out + "\"";
}

// A double literal that reads back exactly (shortest round trip, with a '.' or an exponent).
std::string dbl(double v) {
  std::string s = number(v);
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return s;
}

// A Table property's member as the DSL value it was written as (model-defined frames).
std::string node_expr(const runtime::PropertyNode& n) {
  using Kind = runtime::PropertyNode::Kind;
  switch (n.kind) {
    case Kind::Real: return "num(" + dbl(n.real) + ")";
    case Kind::Integer: return "integer(" + std::to_string(n.integer) + ")";
    case Kind::Boolean: return std::string("boolean(") + (n.boolean ? "true" : "false") + ")";
    case Kind::Text: return "text(" + str(n.text) + ")";
    case Kind::Array: {
      std::string s = "list({";
      for (std::size_t i = 0; i < n.children.size(); ++i) {
        s += (i ? ", " : "") + node_expr(n.children[i]);
      }
      return s + "})";
    }
    case Kind::Struct: {
      std::string s = "table({";
      for (std::size_t i = 0; i < n.children.size(); ++i) {
        s += std::string(i ? ", " : "") + "{" + str(n.children[i].name) + ", " +
             node_expr(n.children[i]) + "}";
      }
      return s + "})";
    }
  }
  return "num(0.0)";
}

std::string value_expr(const ConfigValue& v) {
  auto list = [&](auto&& each, std::size_t n) {
    std::string s = "list({";
    for (std::size_t i = 0; i < n; ++i) s += (i ? ", " : "") + each(i);
    return s + "})";
  };
  switch (v.type) {
    case ValueType::Real:
      return "num(" + dbl(v.real) + ")";
    case ValueType::Integer:
    case ValueType::Count:
      return "integer(" + std::to_string(v.integer) + ")";
    case ValueType::Boolean:
      return std::string("boolean(") + (v.boolean ? "true" : "false") + ")";
    case ValueType::Text:
      return "text(" + str(v.text) + ")";
    case ValueType::RealArray:
      return list([&](std::size_t i) { return "num(" + dbl(v.reals[i]) + ")"; }, v.reals.size());
    case ValueType::IntegerArray:
      return list(
          [&](std::size_t i) {
            return "integer(" + std::to_string(static_cast<long long>(v.reals[i])) + ")";
          },
          v.reals.size());
    case ValueType::TextArray:
      return list([&](std::size_t i) { return "text(" + str(v.texts[i]) + ")"; }, v.texts.size());
    case ValueType::RealMap: {
      std::string s = "table({";
      for (std::size_t i = 0; i < v.texts.size(); ++i) {
        s += std::string(i ? ", " : "") + "{" + str(v.texts[i]) + ", num(" + dbl(v.reals[i]) + ")}";
      }
      return s + "})";
    }
    case ValueType::Table: {
      std::string s = "table({";
      for (std::size_t i = 0; i < v.nodes.size(); ++i) {
        s += std::string(i ? ", " : "") + "{" + str(v.nodes[i].name) + ", " + node_expr(v.nodes[i]) +
             "}";
      }
      return s + "})";
    }
  }
  return "num(0.0)";
}

// `config = {...}` of a component: one inline table of the properties the model gives.
std::string config_expr(const ComponentFacts& c, const std::string& pad,
                        const std::string& urdf_override = {}) {
  std::string s = "{config(" + str(c.path + ".config[1]") + ", table({";
  bool first = true;
  for (const ConfigValue& v : c.config.values) {
    if (!v.given) continue;
    const std::string expr = v.name == "urdf" && !urdf_override.empty()
                                 ? "text(" + str(urdf_override) + ")"
                                 : value_expr(v);
    s += std::string(first ? "" : ",") + "\n" + pad + "    {" + str(v.name) + ", " + expr + "}";
    first = false;
  }
  return s + (first ? "" : "\n" + pad) + "}))}";
}

std::string value_type_enumerator(ValueType t) {
  switch (t) {
    case ValueType::Real:
      return "Real";
    case ValueType::Integer:
      return "Integer";
    case ValueType::Count:
      return "Count";
    case ValueType::Boolean:
      return "Boolean";
    case ValueType::Text:
      return "Text";
    case ValueType::RealArray:
      return "RealArray";
    case ValueType::IntegerArray:
      return "IntegerArray";
    case ValueType::TextArray:
      return "TextArray";
    case ValueType::RealMap:
      return "RealMap";
    case ValueType::Table:
      return "Table";
  }
  return "Real";
}

std::string reals(const std::vector<double>& v) {
  std::string s = "{";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + dbl(v[i]);
  return s + "}";
}
std::string texts(const std::vector<std::string>& v) {
  std::string s = "{";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + str(v[i]);
  return s + "}";
}

}  // namespace

// The drivers that live in their own library of the package (itasc::ros, itasc::mujoco): the
// generated program links it, and registers the type where the library does not itself.
const DriverLibrary* driver_library(std::string_view type) {
  static const DriverLibrary kLibraries[] = {
      {"itasc::RosDriver", "ros", "itasc/drivers/ros.hpp",
       "const runtime::RegisterBuiltin kDriverRegistered(&drivers::ros_driver_type);"},
      {"itasc::MujocoDriver", "mujoco", "", ""},  // linked whole, it registers itself
  };
  for (const DriverLibrary& l : kLibraries) {
    if (l.type == type) return &l;
  }
  return nullptr;
}

namespace {

const char* kHelpers = R"cpp(
  // Plain data for the model's inline config tables (what the Lua loader would have built).
  Value num(double v) {
    Value x;
    x.kind = ValueKind::Number;
    x.number = v;
    return x;
  }
  Value integer(long long v) {
    Value x = num(static_cast<double>(v));
    x.integer = true;
    return x;
  }
  Value boolean(bool v) {
    Value x;
    x.kind = ValueKind::Boolean;
    x.boolean = v;
    return x;
  }
  Value text(std::string v) {
    Value x;
    x.kind = ValueKind::String;
    x.string = std::move(v);
    return x;
  }
  Value list(std::vector<Value> items) {
    Value x;
    x.kind = ValueKind::Table;
    x.array = std::move(items);
    return x;
  }
  Value table(std::vector<std::pair<std::string, Value>> fields) {
    Value x;
    x.kind = ValueKind::Table;
    for (auto& [k, v] : fields) x.fields.push_back({k, {}, std::move(v)});
    return x;
  }
  model::ConfigSource config(std::string path, Value properties) {
    model::ConfigSource c;
    c.kind = model::ConfigSource::Kind::Inline;
    c.properties = std::move(properties);
    c.origin.path = std::move(path);
    return c;
  }
  model::Origin at(std::string path) {
    model::Origin o;
    o.path = std::move(path);
    return o;
  }
  model::IndexRef ref(std::size_t index, std::string name) {
    model::IndexRef r;
    r.index = index;
    r.name = std::move(name);
    return r;
  }
  model::EntityRef entity(model::EntityKind kind, std::size_t index, std::string name) {
    model::EntityRef r;
    r.kind = kind;
    r.index = index;
    r.name = std::move(name);
    return r;
  }
  model::FsmRef fsm(const std::string& dir, std::string file) {
    model::FsmRef f;
    f.uri = "file://" + file;
    f.file = dir + "/" + file;
    return f;
  }
)cpp";

const char* kMain = R"cpp(
  // ---------------------------------------------------------------------------------------------
  // The program: the options and the loop of `itasc run`.

  constexpr const char* kUsage =
      "usage: APP [--duration S] [--period S] [--realtime] [--log FILE] [--quiet]\n"
      "\n"
      "Runs APPNAME with its model compiled in (generated by itasc generate --target cpp).\n"
      "  --duration S   run S seconds (default: until the application's final state, at most 600 "
      "s)\n"
      "  --period S     control period in seconds (default: the model's)\n"
      "  --realtime     pace the loop to the wall clock\n"
      "  --log FILE     every cycle to FILE (.csv or .jsonl): time, q, qdot, object joints, "
      "states\n"
      "  --quiet        only the final line\n"
      "exit status: 0 completed (or --duration elapsed), 2 usage, 3 the run failed\n";

  bool seconds(const char* s, double& out) {
    char* end = nullptr;
    out = std::strtod(s, &end);
    return end != s && *end == '\0' && std::isfinite(out) && out > 0.0;
  }

  std::string fixed(double v, int digits) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", digits, v);
    return buf;
  }

  void append(std::string& line, double v) {
    char buf[32];
    const int n = std::snprintf(buf, sizeof buf, "%.17g", v);
    line.append(buf, static_cast<std::size_t>(n));
  }

  struct Log {
    std::ofstream file;
    bool json = false;
    std::string line;

    void header(const runtime::Engine& e) {
      if (json) return;
      line = "time";
      for (const std::string& n : e.joint_names()) line += ",q[" + n + "]";
      for (const std::string& n : e.joint_names()) line += ",qdot[" + n + "]";
      for (const std::string& n : e.object_joint_names()) line += ",object[" + n + "]";
      for (const std::string& c : e.chart_names()) line += ",state[" + c + "]";
      file << line << '\n';
    }
    void row(const runtime::Engine& e) {
      line.clear();
      auto values = [&](const char* key, std::span<const double> v) {
        if (json) {
          line += std::string(",\"") + key + "\":[";
          for (std::size_t i = 0; i < v.size(); ++i) {
            if (i) line += ',';
            append(line, v[i]);
          }
          line += ']';
        } else {
          for (double x : v) {
            line += ',';
            append(line, x);
          }
        }
      };
      if (json) line += "{\"time\":";
      append(line, e.time());
      values("q", e.q());
      values("qdot", e.qdot());
      values("objects", e.object_q());
      const std::vector<std::string> states = e.active_states();
      if (json) {
        line += ",\"states\":[";
        for (std::size_t i = 0; i < states.size(); ++i) line += (i ? ",\"" : "\"") + states[i] + "\"";
        line += "]}";
      } else {
        for (const std::string& s : states) line += "," + s.substr(s.find(": ") + 2);
      }
      file << line << '\n';
    }
  };

  }  // namespace

  int main(int argc, char** argv) {
    double duration = 0.0, period = 0.0;
    bool realtime = false, quiet = false;
    std::string log_file;
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if ((a == "--duration" || a == "--period") && i + 1 < argc) {
        if (!seconds(argv[++i], a == "--duration" ? duration : period)) {
          std::cerr << a << " takes a positive number of seconds\n" << kUsage;
          return 2;
        }
      } else if (a == "--log" && i + 1 < argc) {
        log_file = argv[++i];
        if (!log_file.ends_with(".csv") && !log_file.ends_with(".jsonl")) {
          std::cerr << "--log " << log_file << ": the name must end in .csv or .jsonl\n";
          return 2;
        }
      } else if (a == "--realtime") {
        realtime = true;
      } else if (a == "--quiet") {
        quiet = true;
      } else if (a == "--help" || a == "-h") {
        std::cout << kUsage;
        return 0;
      } else if (a.find(":=") != std::string::npos) {
        // A ROS remapping (roslaunch passes __name:= and __log:=): the driver's topics are its
        // properties, so there is nothing to remap here.
      } else {
        std::cerr << "unknown argument '" << a << "'\n" << kUsage;
        return 2;
      }
    }
    // The robots and the statechart library of the installed package, unless told otherwise.
    if (const char* d = std::getenv("ITASC_DATA_DIR"); d == nullptr || *d == '\0') {
      setenv("ITASC_DATA_DIR", ITASC_INSTALLED_DATA_DIR, 1);
    }

    const model::Model m = make_model(APP_DIR);
    Diagnostics diags;
    runtime::DeployOptions options;
    options.period = period > 0.0 ? period : kModelPeriod;
    std::unique_ptr<runtime::Engine> engine = runtime::Engine::deploy(m, options, diags);
    std::unique_ptr<runtime::Driver> driver;
    runtime::Measured measured;
    runtime::Command command;
    if (engine) {
      driver = compiled_in_driver(*engine, diags);
      measured = engine->make_measured();
      command = engine->make_command();
    }
    if (!engine || !driver || !driver->open(measured, diags) || diags.has_errors()) {
      render_text(std::cerr, diags);
      std::cerr << APP_NAME << ": could not be deployed\n";
      return 3;
    }
    engine->connect(driver.get());
    Log log;
    if (!log_file.empty()) {
      log.file.open(log_file);
      log.json = log_file.ends_with(".jsonl");
      if (!log.file) {
        std::cerr << "cannot write log file " << log_file << '\n';
        driver->close();
        return 2;
      }
      log.header(*engine);
    }
    if (!quiet) {
      std::cout << APP_NAME << " (compiled in), period " << fixed(engine->period() * 1e3, 3)
                << " ms, driver " << engine->driver_type() << (realtime ? ", real time" : "")
                << '\n';
      engine->on_transition([](const runtime::TransitionRecord& r) {
        std::cout << "[" << fixed(r.time, 3) << " s] " << r.chart << ": "
                  << (r.from.empty() ? std::string("(start)") : r.from) << " -> " << r.to << '\n';
      });
    }

    const double limit = duration > 0.0 ? duration : 600.0;
    const long long cycles_max = std::llround(limit / engine->period());
    long long cycles = 0;
    // The safe stop: a zero command goes to the robot (it must not keep the last one), and the
    // row is logged.
    auto stop_robot = [&] {
      std::fill(command.qdot.begin(), command.qdot.end(), 0.0);
      const runtime::Status w = driver->write(command, engine->driver_view());
      if (!w.ok())
        std::cerr << APP_NAME << ": the zero command could not be sent: " << w.reason << '\n';
      if (log.file.is_open()) log.row(*engine);
    };
    runtime::Status r = engine->start(measured);
    if (r.failed()) {
      stop_robot();
    } else if (log.file.is_open()) {
      log.row(*engine);
    }
    auto next = std::chrono::steady_clock::now();
    const auto dt = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(engine->period()));
    while (r.code == runtime::StatusCode::Working && cycles < cycles_max) {
      r = driver->read(measured);
      if (!r.ok()) {
        r = engine->halt("the driver could not read the robot", r);
        stop_robot();
        break;
      }
      r = engine->update(measured, command);
      ++cycles;
      if (r.failed()) {  // a fault (latched: the command is zero) or the emergency state
        stop_robot();
        break;
      }
      const runtime::Status w = driver->write(command, engine->driver_view());
      if (!w.ok()) {
        r = engine->halt("the driver could not send the command", w);
        stop_robot();
        break;
      }
      if (log.file.is_open()) log.row(*engine);
      if (realtime) {
        next += dt;
        std::this_thread::sleep_until(next);
      }
    }
    driver->close();
    for (const Diagnostic& d : engine->runtime_diagnostics().items()) {
      (quiet ? std::cerr : std::cout) << format_line(d) << '\n';
    }
    const std::string at =
        " at t = " + fixed(engine->time(), 3) + " s (" + std::to_string(cycles) + " cycles)";
    if (r.failed() && r.code != runtime::StatusCode::Emergency) {
      std::cout << "failed" << at << ": " << r.reason << '\n';
      return 3;
    }
    if (engine->completed()) {
      std::cout << "completed: " << APP_NAME << " reached its final state " << engine->final_state()
                << at << '\n';
      return 0;
    }
    if (!engine->finished() && duration > 0.0) {
      std::cout << "stopped after --duration " << fixed(duration, 3) << " s" << at << '\n';
      return 0;
    }
    std::cout << "not completed: " << APP_NAME << " ended in " << engine->final_state() << at << '\n';
    return 3;
  }
)cpp";

}  // namespace

Output generate_cpp(const model::Model& m, const Deployment& d, const Options& options,
                    Diagnostics& diags) {
  Output out;
  const std::string source = base_name(options.model_label.empty() ? m.file : options.model_label);
  const std::string header = "Generated by itasc generate --target cpp from " + source +
                             " (application " + m.application.name + ").";

  // Statecharts beside the program, with the library files they pull in from their own folder
  // (the shipped library comes from the installed package).
  auto ship = [&](const model::FsmRef& f) -> std::string {
    const std::string name = "statecharts/" + base_name(f.file);
    if (out.find(name)) return name;
    const auto text = read_file(f.file);
    if (!text) {
      diags.error(f.origin.path, "cannot read statechart file " + f.file, f.origin.where);
      return name;
    }
    out.files.push_back({name, *text});
    return name;
  };
  // URDFs the model names itself (a `urdf` property) are copied; shipped ones are installed.
  auto urdf_of = [&](const EntityFacts& e) -> std::string {
    if (!e.component.config.given("urdf")) return {};
    const std::string name = "urdf/" + base_name(e.urdf);
    if (!out.find(name)) {
      const auto text = read_file(e.urdf);
      if (!text) {
        diags.error(e.component.path, "cannot read URDF " + e.urdf);
        return {};
      }
      out.files.push_back({name, *text});
    }
    return "file://" + name;
  };

  std::ostringstream o;
  o << "// " << header << "\n"
    << "// The model is compiled in: make_model() builds it as the Lua loader and the checks of\n"
    << "// `itasc generate` left it, each component with the properties the model gives it.\n"
    << "#include <algorithm>\n#include <chrono>\n#include <cmath>\n#include <cstdio>\n#include "
       "<cstdlib>\n"
    << "#include <fstream>\n#include <iostream>\n#include <memory>\n#include <string>\n"
    << "#include <thread>\n#include <utility>\n#include <vector>\n\n"
    << "#include \"itasc/core/diagnostic.hpp\"\n#include \"itasc/dsl/value.hpp\"\n"
    << "#include \"itasc/model/model.hpp\"\n#include \"itasc/runtime/engine.hpp\"\n"
    << "#include \"itasc/runtime/registry.hpp\"\n";
  const std::string driver_type = d.drivers.empty() ? "" : d.drivers.front().type;
  const DriverLibrary* library = driver_library(driver_type);
  if (library != nullptr && !library->header.empty()) {
    o << "#include \"" << library->header << "\"\n";
  }
  o << "\nusing namespace itasc;\nusing dsl::Value;\nusing dsl::ValueKind;\n\nnamespace {\n\n"
    << "constexpr const char* APP_NAME = " << str(m.application.name) << ";\n";
  if (library != nullptr && !library->registration.empty()) {
    o << "// " << driver_type << " joins the registry, as in the `itasc` binary.\n"
      << library->registration << "\n";
  }
  double period = 0.0;
  for (const ComponentFacts& dr : d.drivers) {
    if (dr.config.given("period")) {
      period = dr.config.real("period");
      break;
    }
  }
  o << "// The model's control period (its driver's `period`; 0: the engine's default).\n"
    << "constexpr double kModelPeriod = " << dbl(period) << ";\n";
  o << kHelpers;

  auto level = [&](const std::string& var, const model::Level& l, const std::string& path) {
    o << "  " << var << ".name = " << str(l.name) << ";\n";
    if (!l.uri.empty()) o << "  " << var << ".uri = " << str(l.uri) << ";\n";
    if (!l.dsl_version.empty())
      o << "  " << var << ".dsl_version = " << str(l.dsl_version) << ";\n";
    if (l.fsm) o << "  " << var << ".fsm = fsm(dir, " << str(ship(*l.fsm)) << ");\n";
    o << "  " << var << ".origin = at(" << str(path) << ");\n";
  };
  auto component = [&](const std::string& var, const model::Component& c, const ComponentFacts& f,
                       const std::string& urdf = {}) {
    o << "    " << var << ".type = " << str(c.type) << ";\n";
    if (!c.package.empty()) o << "    " << var << ".package = " << str(c.package) << ";\n";
    o << "    " << var << ".origin = at(" << str(f.path) << ");\n";
    o << "    " << var << ".config = " << config_expr(f, "    ", urdf) << ";\n";
  };

  o << "\n// The application, as `itasc generate` verified it.\nmodel::Model make_model(const "
       "std::string& dir) {\n"
    << "  model::Model m;\n  m.file = dir + \"/" << source
    << " (compiled in)\";\n  m.base_dir = dir;\n";
  level("m.application", m.application, "app");
  for (std::size_t i = 0; i < m.setpoint_generators.size(); ++i) {
    const model::SetpointGenerator& g = m.setpoint_generators[i];
    o << "  {\n    model::SetpointGenerator& g = m.setpoint_generators.emplace_back();\n"
      << "    g.name = " << str(g.name) << ";\n    g.task = ref(" << g.task.index << ", "
      << str(g.task.name) << ");\n";
    component("g", g, d.generators[i]);
    o << "  }\n";
  }
  for (const model::Driver& dr : m.drivers) {
    o << "  {\n    // Its properties are driver_config()'s: the driver is built by "
         "compiled_in_driver() below.\n"
      << "    model::Driver& d = m.drivers.emplace_back();\n    d.name = " << str(dr.name) << ";\n"
      << "    d.type = " << str(d.drivers[static_cast<std::size_t>(&dr - m.drivers.data())].type)
      << ";\n"
      << "    d.robot = ref(" << dr.robot.index << ", " << str(dr.robot.name) << ");\n"
      << "    d.origin = at(\"app.drivers[" << (&dr - m.drivers.data()) + 1 << "]\");\n  }\n";
  }
  level("m.itasc", m.itasc, "app.itasc");
  for (std::size_t i = 0; i < m.robots.size(); ++i) {
    o << "  {\n    model::Robot& r = m.robots.emplace_back();\n    r.name = "
      << str(m.robots[i].name) << ";\n";
    component("r", m.robots[i], d.robots[i].component, urdf_of(d.robots[i]));
    o << "  }\n";
  }
  for (std::size_t i = 0; i < m.objects.size(); ++i) {
    o << "  {\n    model::Object& r = m.objects.emplace_back();\n    r.name = "
      << str(m.objects[i].name) << ";\n";
    component("r", m.objects[i], d.objects[i].component, urdf_of(d.objects[i]));
    o << "  }\n";
  }
  auto entity_ref = [&](const model::EntityRef& e) {
    return std::string("entity(model::EntityKind::") +
           (e.kind == model::EntityKind::Robot ? "Robot" : "Object") + ", " +
           std::to_string(e.index) + ", " + str(e.name) + ")";
  };
  for (std::size_t i = 0; i < m.scene.size(); ++i) {
    const model::ScenePlacement& s = m.scene[i];
    o << "  {\n    model::ScenePlacement& s = m.scene.emplace_back();\n    s.entity = "
      << entity_ref(s.entity) << ";\n"
      << "    s.rotation = " << reals({s.rotation.begin(), s.rotation.end()}) << ";\n"
      << "    s.position = " << reals({s.position.begin(), s.position.end()}) << ";\n"
      << "    s.origin = at(\"app.itasc.scene[" << i + 1 << "]\");\n  }\n";
  }
  for (std::size_t i = 0; i < m.task_settings.size(); ++i) {
    const model::TaskSetting& s = m.task_settings[i];
    o << "  {\n    model::TaskSetting& s = m.task_settings.emplace_back();\n"
      << "    s.task = ref(" << s.task.index << ", " << str(s.task.name) << ");\n"
      << "    s.weight = " << dbl(s.weight) << ";\n    s.priority = " << s.priority << ";\n";
    for (const auto& [name, f] : {std::pair{"o1", &s.o1}, std::pair{"o2", &s.o2}}) {
      if (*f) {
        o << "    s." << name << " = model::FrameRef{" << entity_ref((*f)->entity) << ", "
          << str((*f)->frame) << "};\n";
      }
    }
    if (s.robot)
      o << "    s.robot = ref(" << s.robot->index << ", " << str(s.robot->name) << ");\n";
    o << "    s.origin = at(\"app.itasc.task_settings[" << i + 1 << "]\");\n  }\n";
  }
  o << "  m.solver.name = " << str(m.solver.name) << ";\n  {\n    model::Solver& r = m.solver;\n";
  component("r", m.solver, d.solver);
  o << "  }\n";
  for (std::size_t i = 0; i < m.tasks.size(); ++i) {
    const model::Task& t = m.tasks[i];
    o << "  {\n    model::Task& t = m.tasks.emplace_back();\n";
    level("t", t, "app.itasc.tasks[" + std::to_string(i + 1) + "]");
    if (t.vkc) {
      o << "    t.vkc.emplace();\n";
      component("(*t.vkc)", *t.vkc, *d.tasks[i].vkc);
      o << "    t.vkc->chain = {";
      for (std::size_t k = 0; k < t.vkc->chain.size(); ++k) {
        o << (k ? ", " : "") << "model::ChainPrimitive::" << model::to_string(t.vkc->chain[k]);
      }
      o << "};\n";
    }
    component("t.cc", t.cc, d.tasks[i].cc);
    o << "    t.setting = " << t.setting << ";\n  }\n";
  }
  o << "  return m;\n}\n";

  // The driver: its type's factory with its checked properties.
  o << "\n// The driver's properties (from the model's driver file, checked), as values.\n"
    << "runtime::Config driver_config() {\n  runtime::Config c;\n";
  if (!d.drivers.empty()) {
    for (const ConfigValue& v : d.drivers.front().config.values) {
      o << "  {\n    runtime::ConfigValue& v = c.values.emplace_back();\n    v.name = "
        << str(v.name) << ";\n"
        << "    v.type = runtime::ValueType::" << value_type_enumerator(v.type) << ";\n"
        << "    v.given = " << (v.given ? "true" : "false") << ";\n";
      if (v.real != 0.0) o << "    v.real = " << dbl(v.real) << ";\n";
      if (v.integer != 0) o << "    v.integer = " << v.integer << ";\n";
      if (v.boolean) o << "    v.boolean = true;\n";
      if (!v.text.empty()) o << "    v.text = " << str(v.text) << ";\n";
      if (!v.reals.empty()) o << "    v.reals = " << reals(v.reals) << ";\n";
      if (!v.texts.empty()) o << "    v.texts = " << texts(v.texts) << ";\n";
      o << "    v.model_path = " << str(d.drivers.front().path + "." + v.name) << ";\n  }\n";
    }
  }
  o << "  return c;\n}\n\n"
    << "std::unique_ptr<runtime::Driver> compiled_in_driver(const runtime::Engine& engine, "
       "Diagnostics& diags) {\n"
    << "  const runtime::ComponentType* t = "
       "runtime::builtin_registry().find(engine.driver_type());\n"
    << "  if (t == nullptr || !t->make_driver) {\n"
    << "    diags.error(\"app.drivers\", \"no driver type '\" + std::string(engine.driver_type()) "
       "+ \"' in the registry\");\n"
    << "    return nullptr;\n  }\n"
    << "  return t->make_driver(driver_config(), engine.driver_context());\n}\n";
  std::string main_text = kMain;
  for (std::size_t p = main_text.find("APPNAME"); p != std::string::npos;
       p = main_text.find("APPNAME")) {
    main_text.replace(p, 7, m.application.name);
  }
  o << main_text;
  out.files.push_back({"main.cpp", o.str()});

  const std::string project = identifier(m.application.name);
  std::ostringstream cmake;
  cmake << "# " << header << "\n"
        << "#   cmake -S . -B build && cmake --build build && build/app\n"
        << "cmake_minimum_required(VERSION 3.25)\n"
        << "project(" << project << " LANGUAGES CXX)\n"
        << "set(CMAKE_CXX_STANDARD 20)\nset(CMAKE_CXX_STANDARD_REQUIRED ON)\n"
        << "if(NOT CMAKE_BUILD_TYPE)\n  set(CMAKE_BUILD_TYPE Release)\nendif()\n"
        << "find_package(itasc REQUIRED"
        << (library != nullptr ? " COMPONENTS " + library->component : std::string()) << ")\n"
        << "add_executable(app main.cpp)\n"
        << "target_link_libraries(app PRIVATE itasc::itasc"
        << (library != nullptr ? " itasc::" + library->component : std::string()) << ")\n"
        << "# The statecharts beside this file; the installed robots and statechart library.\n"
        << "target_compile_definitions(app PRIVATE APP_DIR=\"${CMAKE_CURRENT_SOURCE_DIR}\"\n"
        << "  ITASC_INSTALLED_DATA_DIR=\"${itasc_DATA_DIR}\")\n";
  out.files.push_back({"CMakeLists.txt", cmake.str()});

  std::ostringstream readme;
  readme
      << header << "\n\n"
      << "  main.cpp        the program: make_model() builds the verified model, then the loop of\n"
      << "                  `itasc run` (options --duration, --period, --realtime, --log, "
         "--quiet)\n"
      << "  CMakeLists.txt  find_package(itasc); the program is build/app\n"
      << "  statecharts/    the model's statecharts, loaded at start-up\n\n"
      << "Build and run: cmake -S . -B build && cmake --build build && build/app\n"
      << "(with the package installed elsewhere: -DCMAKE_PREFIX_PATH=<its prefix>)\n";
  out.files.push_back({"README.txt", readme.str()});
  return out;
}

}  // namespace itasc::codegen::detail
