// Stall detection (not installed): a task whose error has not decreased for
// DeployOptions::stall_time seconds while the command was limited (a joint at its position
// limit, the uniform velocity scaling, the acceleration limit) is stalled; the engine raises
// e_stalled and e_<task>_stalled once per stall and names the task and the joint (TaskView).
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "itasc/runtime/engine.hpp"

namespace itasc::runtime {

// Relative and absolute decrease of a task's error that counts as progress.
inline constexpr double kStallProgressRelative = 1e-3;
inline constexpr double kStallProgressAbsolute = 1e-6;
// Of the cycles without progress, at least this share must have been limited.
inline constexpr double kStallLimitedShare = 0.5;

// Data's part of stall detection (the setting and the event ids are the Deployment's).
struct StallWatch {
  struct Task {
    double best = std::numeric_limits<double>::infinity();  // lowest error since progress
    double since = 0.0;                                     // time of the last progress
    long long cycles = 0;                                   // cycles since then
    long long limited = 0;                                  // of those, limited ones
    std::vector<long long> by_joint;                        // limited cycles per joint since then
    bool stalled = false;  // raised for the current stall (re-armed by progress)
    Stall last;            // the latest stall (joint names view the engine's)
  };
  std::vector<Task> tasks;
  // This cycle's limit: the joint that bounded the command, and how (-1, None: free).
  int joint = -1;
  StallLimit limit = StallLimit::None;
  std::vector<StallLimit> joint_limit;  // per joint: how it was limited last
};

}  // namespace itasc::runtime
