#include <iostream>
#include <string>
#include <vector>

#include "command.hpp"

namespace itasc::cli {

namespace {
std::vector<Command>& registry() {
  static std::vector<Command> r;
  return r;
}

void print_overview(std::ostream& out) {
  out << "usage: itasc <command> [options]\n\ncommands:\n";
  for (const Command& c : commands()) {
    out << "  " << c.name << std::string(c.name.size() < 10 ? 10 - c.name.size() : 1, ' ')
        << c.summary << '\n';
  }
  out << "\n`itasc <command> --help` shows a command's options.\n";
}
}  // namespace

const std::vector<Command>& commands() { return registry(); }

CommandRegistrar::CommandRegistrar(Command c) { registry().push_back(c); }

}  // namespace itasc::cli

int main(int argc, char** argv) {
  using namespace itasc::cli;
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    print_overview(args.empty() ? std::cerr : std::cout);
    return args.empty() ? kUsage : kOk;
  }
  if (args[0] == "--version") {
    std::cout << "itasc 0.1.0 (iTaSC meta-model 0.1)\n";
    return kOk;
  }
  for (const Command& c : commands()) {
    if (c.name == args[0]) {
      std::vector<std::string> rest(args.begin() + 1, args.end());
      for (const std::string& a : rest) {
        if (a == "--help" || a == "-h") {
          std::cout << c.usage;
          return kOk;
        }
      }
      return c.run(rest, std::cout, std::cerr);
    }
  }
  std::cerr << "itasc: unknown command '" << args[0] << "'\n\n";
  print_overview(std::cerr);
  return kUsage;
}
