#include "lsp_client.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <stdexcept>

namespace itasc::lsp::testing {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

LspClient::LspClient(const std::string& binary, const std::string& stderr_file) {
  int to_server[2], from_server[2];
  if (::pipe2(to_server, O_CLOEXEC) != 0 || ::pipe2(from_server, O_CLOEXEC) != 0)
    throw std::runtime_error("pipe failed");
  pid_ = ::fork();
  if (pid_ < 0) throw std::runtime_error("fork failed");
  if (pid_ == 0) {
    ::dup2(to_server[0], 0);
    ::dup2(from_server[1], 1);
    const int err = ::open(stderr_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    if (err >= 0) ::dup2(err, 2);
    ::execl(binary.c_str(), binary.c_str(), "lsp", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(to_server[0]);
  ::close(from_server[1]);
  in_ = to_server[1];
  out_ = from_server[0];
  // A server that dies must fail the test, not kill it with SIGPIPE.
  ::signal(SIGPIPE, SIG_IGN);
}

LspClient::~LspClient() {
  if (pid_ > 0) finish(std::chrono::milliseconds(5000));
  if (out_ >= 0) ::close(out_);
}

void LspClient::send_raw(const std::string& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(in_, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;  // the server is gone: the next read says so
    done += static_cast<std::size_t>(n);
  }
}

void LspClient::send(const json& msg) {
  const std::string body = msg.dump();
  send_raw("Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body);
}

std::optional<json> LspClient::next(std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    // A whole message in the buffer?
    if (const std::size_t end = buffer_.find("\r\n\r\n"); end != std::string::npos) {
      const std::string header = buffer_.substr(0, end);
      const std::size_t at = header.find("Content-Length: ");
      if (at == std::string::npos) throw std::runtime_error("reply without Content-Length");
      const std::size_t length = std::stoul(header.substr(at + 16));
      if (buffer_.size() >= end + 4 + length) {
        const std::string body = buffer_.substr(end + 4, length);
        buffer_.erase(0, end + 4 + length);
        return json::parse(body);
      }
    }
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    if (left <= 0) return std::nullopt;
    pollfd p{out_, POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(left));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return std::nullopt;
    char chunk[65536];
    const ssize_t n = ::read(out_, chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return std::nullopt;  // stdout closed: the server ended
    buffer_.append(chunk, static_cast<std::size_t>(n));
  }
}

std::vector<json> LspClient::request(const std::string& method, const json& params,
                                     std::chrono::milliseconds timeout) {
  const int id = ++next_id_;
  send({{"jsonrpc", "2.0"}, {"id", id}, {"method", method}, {"params", params}});
  std::vector<json> out;
  const auto deadline = Clock::now() + timeout;
  while (Clock::now() < deadline) {
    auto m = next(std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()));
    if (!m) break;
    out.push_back(*m);
    if (m->contains("id") && (*m)["id"] == id && !m->contains("method")) return out;
  }
  return {};
}

std::vector<json> LspClient::notify(const std::string& method, const json& params,
                                    std::chrono::milliseconds timeout) {
  send({{"jsonrpc", "2.0"}, {"method", method}, {"params", params}});
  std::vector<json> out = request("$/itasc/barrier", json::object(), timeout);
  if (!out.empty()) out.pop_back();
  return out;
}

int LspClient::finish(std::chrono::milliseconds timeout) {
  if (pid_ <= 0) return -1;
  if (in_ >= 0) {
    ::close(in_);
    in_ = -1;
  }
  const auto deadline = Clock::now() + timeout;
  int status = 0;
  for (;;) {
    const pid_t r = ::waitpid(pid_, &status, WNOHANG);
    if (r == pid_) break;
    if (Clock::now() >= deadline) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, &status, 0);
      pid_ = -1;
      return -1;
    }
    ::usleep(10'000);
  }
  pid_ = -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace itasc::lsp::testing
