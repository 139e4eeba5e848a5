// The ROS side of itasc::RosDriver, in C++17 (see itasc/drivers/ros_options.hpp for why):
// subscriptions, publishers, the publishing thread and the fault logic. RosDriver (C++20)
// translates the engine's Measured / Command / DriverView to and from these plain arrays.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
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
  // Blocks until every joint has a fresh sample (see RosDriver). Allocates nothing.
  LinkStatus read(double* q, double* qdot, double& time) noexcept;
  // Hands the command (and, at tf_period, the frames) to the publishing thread.
  LinkStatus write(const double* qdot, std::size_t n, const Eigen::Isometry3d* frames,
                   std::size_t n_frames) noexcept;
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
