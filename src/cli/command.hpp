// The `itasc` subcommands. Each src/cli/cmd_*.cpp registers one with a static CommandRegistrar.
#pragma once

#include <iosfwd>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace itasc::cli {

// Exit codes shared by every command.
enum ExitCode : int { kOk = 0, kModelErrors = 1, kUsage = 2 };

struct Command {
  std::string_view name;
  std::string_view summary;  // one line for `itasc --help`
  std::string_view usage;    // full usage text for `itasc <name> --help`
  int (*run)(std::span<const std::string> args, std::ostream& out, std::ostream& err);
};

const std::vector<Command>& commands();

struct CommandRegistrar {
  explicit CommandRegistrar(Command c);
};

}  // namespace itasc::cli
