// `itasc lsp`: the Language Server Protocol for model files, .cpf property files and statechart
// files. Diagnostics are exactly `itasc check`'s (one load of the application with every check,
// the editor's unsaved buffers read instead of the files on disk); completion, hover, go to
// definition and document symbols come from the metamodel, the component registry, the URDFs and
// the text being typed.
//
//   itasc::lsp::Server server;
//   for (const std::string& message : incoming) for (auto& out : server.handle(message)) send(out);
//
// run() does that over stdio with the protocol's Content-Length framing. Nothing a client sends
// ends the server but `exit`: a malformed message is answered with a JSON-RPC error, a model that
// loops or eats memory ends in the sandbox's diagnostic.
#pragma once

#include <cstddef>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

namespace itasc::lsp {

struct ServerOptions {
  // Largest message accepted (bytes); a larger one is skipped with an error.
  std::size_t max_message_bytes = std::size_t{64} << 20;
};

class Server {
 public:
  explicit Server(ServerOptions options = {});
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // One JSON-RPC message in (the body, without framing); the responses and notifications it
  // causes, in order (bodies).
  std::vector<std::string> handle(const std::string& message);
  // True once `exit` was received; exit_code() is 0 when `shutdown` came first (the protocol).
  bool exited() const;
  int exit_code() const;

  // Reads framed messages from `in` until `exit` or end of input, writes framed replies to
  // `out`, problems with the framing to `log`. Returns the exit code.
  int run(std::istream& in, std::ostream& out, std::ostream& log);

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// The protocol's framing: "Content-Length: N\r\n\r\n" + N bytes.
std::string frame(const std::string& body);

}  // namespace itasc::lsp
