#include "orocos_script.hpp"

#include <set>
#include <sstream>

#include "common.hpp"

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
    case ValueType::Table:  // written member by member (node_cpf)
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

// A Table property's member as written (a model-defined frame: a struct of a string and arrays).
void node_cpf(std::ostringstream& o, const std::string& pad, const runtime::PropertyNode& n) {
  using Kind = runtime::PropertyNode::Kind;
  switch (n.kind) {
    case Kind::Real: simple(o, pad, n.name, "double", number(n.real)); return;
    case Kind::Integer: simple(o, pad, n.name, "long", std::to_string(n.integer)); return;
    case Kind::Boolean: simple(o, pad, n.name, "bool", n.boolean ? "1" : "0"); return;
    case Kind::Text: simple(o, pad, n.name, "string", n.text); return;
    case Kind::Array:
    case Kind::Struct:
      o << pad << "<struct name=\"" << xml_escape(n.name) << "\" type=\""
        << (n.kind == Kind::Array ? "array" : xml_escape(n.name)) << "\">\n";
      for (std::size_t i = 0; i < n.children.size(); ++i) {
        runtime::PropertyNode c = n.children[i];
        if (n.kind == Kind::Array) c.name = "Element" + std::to_string(i);
        node_cpf(o, pad + "  ", c);
      }
      o << pad << "</struct>\n";
      return;
  }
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

}  // namespace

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
    } else if (s.type == ValueType::Table) {
      o << "  <struct name=\"" << xml_escape(s.name) << "\" type=\"" << xml_escape(s.name) << "\">";
      o << "<description>" << xml_escape(s.doc) << "</description>\n";
      for (const runtime::PropertyNode& n : v->nodes) node_cpf(o, "    ", n);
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

namespace {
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

}  // namespace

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

}  // namespace itasc::codegen::detail
