// A scripted LSP client: starts the real `itasc lsp` with pipes on its stdin and stdout, writes
// framed JSON-RPC messages and reads framed replies, each read bounded by a wall-clock timeout so
// a server that hangs fails the test instead of hanging it.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace itasc::lsp::testing {

class LspClient {
 public:
  // Starts `binary lsp`; its stderr goes to `stderr_file`.
  LspClient(const std::string& binary, const std::string& stderr_file);
  ~LspClient();  // closes stdin and waits for the process (killed if it does not end)
  LspClient(const LspClient&) = delete;
  LspClient& operator=(const LspClient&) = delete;

  // Writes `body` framed ("Content-Length: N\r\n\r\n" + body), or raw bytes as they are.
  void send(const nlohmann::json& msg);
  void send_raw(const std::string& bytes);

  // The next message from the server, or nothing when none came within `timeout` (or stdout
  // closed).
  std::optional<nlohmann::json> next(std::chrono::milliseconds timeout);

  // Sends a request and returns every message up to and including its reply (the reply last).
  // Empty when the reply did not come within `timeout`.
  std::vector<nlohmann::json> request(const std::string& method, const nlohmann::json& params,
                                      std::chrono::milliseconds timeout);
  // Sends a notification, then a request the server cannot know (answered with an error) as a
  // barrier: the server handles messages in order, so everything before the barrier's reply is
  // what the notification caused. The barrier's reply is not in the result.
  std::vector<nlohmann::json> notify(const std::string& method, const nlohmann::json& params,
                                     std::chrono::milliseconds timeout);

  // Closes the server's stdin and waits for it to end; its exit status, or -1 if it had to be
  // killed after `timeout`.
  int finish(std::chrono::milliseconds timeout);

 private:
  pid_t pid_ = -1;
  int in_ = -1;   // the server's stdin
  int out_ = -1;  // the server's stdout
  std::string buffer_;
  int next_id_ = 1000;
};

}  // namespace itasc::lsp::testing
