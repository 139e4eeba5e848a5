// Synthetic applications for the scaling cases (bench_scaling.cpp), the memory figures
// (memory.cpp) and the two-robot scene (bench_runtime.cpp), written as files an `itasc run` reads.
//
// The synthetic robot of 7k joints is a tree: a torso of k revolute joints (axes z, y, z, ...)
// and k six-joint arms, arm a branching off torso link a + 1 (turned by 2 pi a / k about z), each
// ending in a fixed tool frame arm<a>_tip. Level l of an application (priority l + 1) holds one
// 6-row task: the Cartesian VKC from a fixed object's frame to one frame of arm l mod k (its
// tip, then its wrist, then its elbow link as l / k grows), a proportional controller and a
// relative nAxesGeneratorPos (a 5 cm, 0.1 rad move).
#pragma once

#include <string>

#include "itasc/core/diagnostic.hpp"

namespace itasc::bench {

// The errors of `d`, one line each (for a skipped benchmark's message).
std::string errors_of(const Diagnostics& d);

// Joints of the synthetic robot with k arms.
inline int synthetic_joints(int arms) { return 7 * arms; }

std::string synthetic_urdf(int arms);

// Writes robot.urdf and app.lua of the application (levels priority levels, HQP or WDLS)
// into a fresh folder under the system's temporary folder; returns the app.lua path.
std::string write_synthetic_app(int arms, int levels, bool hqp);

// The name of level l's setpoint generator in that application, and the robot frame its task
// moves (o2).
std::string synthetic_generator(int level);
std::string synthetic_level_frame(int level, int arms);

// Writes app.lua of two PR2s, each before its own cupboard, each opening its drawer's reach
// phase as the drawer example does (the example's tasks.lua and property files are referenced
// from the source tree); returns the app.lua path.
std::string write_two_pr2_app();

}  // namespace itasc::bench
