// The ROS side of itasc::RosDriver, in C++17 (see itasc/drivers/ros_options.hpp for why):
// subscriptions, publishers, the publishing thread and the fault logic. RosDriver (C++20)
// translates the engine's Measured / Command / DriverView to and from these plain arrays.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "itasc/drivers/ros_options.hpp"

namespace itasc::drivers::detail {

struct LinkSetup {
  RosDriverOptions options;
  std::vector<std::string> joints;  // the engine's joint order
  std::vector<std::string> frames;  // DriverContext::frames, broadcast on /tf
  struct Root {
    std::string link;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  };
  std::vector<Root> roots;  // world -> root link of each robot, broadcast with the frames
  // SceneElements located by TF or a PoseStamped topic (DriverContext::external_frames order).
  struct External {
    std::string entity, path;
    bool tf = true;
    std::string source;  // TF frame or topic
  };
  std::vector<External> externals;
  std::vector<std::string> tasks;  // the engine's tasks, for diagnostics
  std::vector<int> levels;         // the solver's levels by priority number
};

// One period's task errors and solver status, copied by the control thread (allocation-free:
// every vector is sized at setup) and published as diagnostic_msgs/DiagnosticArray.
struct DiagnosticsSample {
  static constexpr std::size_t kMaxErrors = 32;  // error entries kept per task
  struct Task {
    bool enabled = true;
    bool feature_space = false;
    int priority = 1;
    double weight = 1.0;
    double position_error = 0.0, orientation_error = 0.0, distance = 0.0, angle = 0.0;
    std::size_t n_error = 0;  // entries of `errors` used, at most kMaxErrors
    double errors[kMaxErrors] = {};
  };
  struct Level {
    std::string_view status = "ok";  // static text (solver::to_string)
    bool ok = true;
    double residual_norm = 0.0, residual_norm_before = 0.0, damping = 0.0;
    int dof_available = 0, iterations = 0;
  };
  double time = 0.0;          // the engine's
  std::string_view solver;    // the solver's type (static text)
  std::vector<Task> tasks;    // LinkSetup::tasks order
  std::vector<Level> levels;  // LinkSetup::levels order
  std::size_t n_tasks = 0, n_levels = 0;
};

enum class LinkCode : std::uint8_t { Ok, Failed, NotOpen, WrongSize, NotFinite };
struct LinkStatus {
  LinkCode code = LinkCode::Ok;
  const char* reason = "";  // static text, or the link's own buffer (valid while it lives)
  int index = -1;
};

class RosLink {
 public:
  explicit RosLink(LinkSetup setup);
  ~RosLink();
  RosLink(const RosLink&) = delete;
  RosLink& operator=(const RosLink&) = delete;

  // Joins the graph and waits for the robot (every joint seen, every command topic heard);
  // fills q and qdot. On failure: `error`, a `help` line, and the property it concerns ("" when
  // none).
  bool open(double* q, double* qdot, std::string& error, std::string& help, std::string& property);
  // Blocks until every joint has a fresh sample (see RosDriver); the latest pose of every
  // External into poses/valid (LinkSetup::externals order). Allocates nothing.
  LinkStatus read(double* q, double* qdot, double& time, Eigen::Isometry3d* poses = nullptr,
                  std::uint8_t* valid = nullptr) noexcept;
  // The latest pose of every External (after open: each has one).
  void external_poses(Eigen::Isometry3d* poses, std::uint8_t* valid) const;
  // Hands the command (and, at tf_period, the frames) to the publishing thread.
  LinkStatus write(const double* qdot, std::size_t n, const Eigen::Isometry3d* frames,
                   std::size_t n_frames) noexcept;
  // The diagnostics slot, locked, when a message is due (diagnostics_period since the last) and
  // a topic is set; else nullptr. Fill it, then commit_diagnostics() (only after a non-null).
  DiagnosticsSample* begin_diagnostics() noexcept;
  void commit_diagnostics() noexcept;
  void take_events(std::vector<std::string>& out);
  enum class Text : std::uint8_t { Event, Transition, State };
  void publish_text(const std::string& text, Text topic = Text::Event);
  void close() noexcept;
  std::vector<double> latencies() const;
  const RosDriverOptions& options() const noexcept;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace itasc::drivers::detail
