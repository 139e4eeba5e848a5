#include "ros_harness.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

namespace itasc::testing {

bool ChildProcess::start(const std::vector<std::string>& argv, const std::string& log) {
  stop();
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) return false;
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
      ::close(fd);
    }
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execvp(args[0], args.data());
    _exit(127);
  }
  pid_ = pid;
  status_ = -1;
  return true;
}

namespace {
int decode(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}
}  // namespace

int ChildProcess::wait(double timeout_s) {
  if (pid_ <= 0) return status_;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    int status = 0;
    const pid_t r = waitpid(pid_, &status, WNOHANG);
    if (r == pid_) {
      pid_ = -1;
      status_ = decode(status);
      return status_;
    }
    if (std::chrono::steady_clock::now() >= deadline) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

int ChildProcess::stop(int signal, double grace_s) {
  if (pid_ <= 0) return status_;
  kill(pid_, signal);
  if (wait(grace_s) >= 0 || pid_ <= 0) return status_;
  kill(pid_, SIGKILL);
  int status = 0;
  waitpid(pid_, &status, 0);
  pid_ = -1;
  status_ = decode(status);
  return status_;
}

int free_loopback_port() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return -1;
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  int port = -1;
  socklen_t len = sizeof addr;
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0 &&
      getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0)
    port = ntohs(addr.sin_port);
  ::close(fd);
  return port;
}

namespace {
bool accepts(int port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return false;
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  const bool ok = connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
  ::close(fd);
  return ok;
}
}  // namespace

bool RosMaster::start(std::string& error) {
  char tmpl[] = "/tmp/itasc_ros_XXXXXX";
  if (mkdtemp(tmpl) == nullptr) {
    error = "cannot make a temporary folder";
    return false;
  }
  dir_ = tmpl;
  setenv("ROS_HOME", (dir_ + "/home").c_str(), 1);
  setenv("ROS_LOG_DIR", (dir_ + "/log").c_str(), 1);
  setenv("ROS_IP", "127.0.0.1", 1);
  setenv("ROS_HOSTNAME", "127.0.0.1", 1);
  // A port another test took between free_loopback_port() and the bind: try another.
  for (int attempt = 0; attempt < 3; ++attempt) {
    const int port = free_loopback_port();
    if (port <= 0) continue;
    uri_ = "http://127.0.0.1:" + std::to_string(port);
    setenv("ROS_MASTER_URI", uri_.c_str(), 1);
    if (!process_.start({"rosmaster", "--core", "-p", std::to_string(port)},
                        dir_ + "/master.log")) {
      error = "cannot start rosmaster";
      return false;
    }
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (std::chrono::steady_clock::now() < deadline) {
      if (accepts(port)) return true;
      if (process_.wait(0.0) >= 0) break;  // it exited (port taken?)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    process_.stop(SIGINT);
  }
  error = "rosmaster did not come up; its log: " + read_text(dir_ + "/master.log");
  return false;
}

void RosMaster::stop() {
  process_.stop(SIGINT, 3.0);
  if (!dir_.empty()) {
    std::error_code ec;  // the folder holds only what the master and the tests wrote
    std::filesystem::remove_all(dir_, ec);
    dir_.clear();
  }
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace itasc::testing
