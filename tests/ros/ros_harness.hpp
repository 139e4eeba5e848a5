// Test support for the ROS tests: child processes that die with the test, and a real ROS master
// (rosmaster) on a free loopback port, with ROS_HOME and the logs in a temporary folder.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace itasc::testing {

// A child process; stop() (or the destructor) ends it. It also dies when the test process dies
// (PR_SET_PDEATHSIG), so a crashed test leaves no master behind.
class ChildProcess {
 public:
  ChildProcess() = default;
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ~ChildProcess() { stop(); }

  // argv[0] is the program (searched on PATH); stdout and stderr go to `log`.
  bool start(const std::vector<std::string>& argv, const std::string& log);
  // SIGTERM (SIGINT for masters), then SIGKILL after `grace_s`; returns the exit status
  // (128 + signal when killed), -1 when nothing ran.
  int stop(int signal = 15, double grace_s = 3.0);
  // Waits up to `timeout_s` for the child to exit by itself; its exit status, or -1 on timeout.
  int wait(double timeout_s);
  bool running() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  int status_ = -1;
};

// A free TCP port on 127.0.0.1 (bound and released; the master binds it right after).
int free_loopback_port();

// rosmaster --core on a free loopback port. start() sets ROS_MASTER_URI, ROS_IP, ROS_HOSTNAME,
// ROS_HOME and ROS_LOG_DIR for this process and its children, and waits until the master
// accepts connections.
class RosMaster {
 public:
  RosMaster() = default;
  ~RosMaster() { stop(); }
  bool start(std::string& error);
  void stop();
  const std::string& uri() const { return uri_; }
  const std::string& dir() const { return dir_; }  // the temporary folder (logs, records)

 private:
  ChildProcess process_;
  std::string uri_, dir_;
};

// The whole text of a file ("" when unreadable).
std::string read_text(const std::string& path);

}  // namespace itasc::testing
