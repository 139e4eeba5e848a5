// `itasc lsp`: the language server, over stdio (editors start it; see editors/).
#include <iostream>
#include <ostream>

#include "command.hpp"
#include "itasc/lsp/server.hpp"

namespace itasc::cli {
namespace {

constexpr std::string_view kUsageText =
    "usage: itasc lsp\n"
    "\n"
    "Speaks the Language Server Protocol (JSON-RPC over stdin/stdout) for model files, .cpf\n"
    "property files and statechart files: the diagnostics of `itasc check` as you type (from the\n"
    "unsaved buffers), completion, hover, go to definition and document symbols. An editor\n"
    "starts it; editors/ has set-ups for VS Code and Neovim.\n"
    "\n"
    "exit status: 0 after shutdown and exit, 1 when the input ended or exit came without "
    "shutdown\n";

int run_lsp(std::span<const std::string> args, std::ostream& out, std::ostream& err) {
  if (!args.empty()) {
    err << "itasc lsp: takes no arguments (got " << args[0] << ")\n" << kUsageText;
    return kUsage;
  }
  std::ios::sync_with_stdio(false);
  lsp::Server server;
  return server.run(std::cin, out, err);
}

const CommandRegistrar reg{
    {"lsp", "the language server for editors (LSP over stdio)", kUsageText, run_lsp}};

}  // namespace
}  // namespace itasc::cli
