// The pieces of --target orocos that are not Orocos-specific knowledge: Orocos XML property files
// and the deployment script as a list of statements rendered both as a Deployer `.ops` script and
// as `rttlua` (so the two forms say the same thing). Split from orocos.cpp, which decides what
// the statements are.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "itasc/codegen/deployment.hpp"
#include "itasc/model/model.hpp"

namespace itasc::codegen::detail {

// The properties the model gives a component (its .cpf files and inline tables, merged), as one
// Orocos property file. Defaults the model does not write stay the component's own.
std::string component_cpf(const ComponentFacts& c, const std::string& header);

// A LuaComponent supervisor's properties: plain values and string tables ([S1], [S2]).
struct SupervisorProperty {
  std::string name;
  std::string type;  // "int", "string" or "string[]"
  std::vector<std::string> values;
};

std::string supervisor_cpf(const std::vector<SupervisorProperty>& props, const std::string& header);

// ---------------------------------------------------------------------------------------------
// The deployment script, as statements rendered to .ops and to rttlua.

struct Arg {
  enum class Kind { Text, Number, Frame } kind = Kind::Text;
  std::string text;
  double number = 0.0;
  std::array<double, 9> rotation{};
  std::array<double, 3> position{};
};
inline Arg text(std::string s) { return {Arg::Kind::Text, std::move(s), 0.0, {}, {}}; }
inline Arg num(double v) { return {Arg::Kind::Number, {}, v, {}, {}}; }
inline Arg frame(const model::ScenePlacement& s) {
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

}  // namespace itasc::codegen::detail
