// Joint saturation (not installed): the solver's command brought within each joint's box for
// this cycle (velocity limit, the position limit reached in one period, the acceleration limit
// around the last command) without slowing the joints that are inside theirs. A joint outside
// its box is fixed at the bound it crossed and the whole hierarchy is solved again for the
// other joints, its contribution subtracted from every row (as in the saturation in the null
// space of Flacco, De Luca and Khatib, ICRA 2012), until no free joint is outside: the tasks
// keep their priorities and get what the free joints can still do.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "itasc/solver/problem.hpp"

namespace itasc::runtime {

// Which bound of a joint's box is the binding one.
enum class BoxBound : std::uint8_t { Velocity, Position, Acceleration };

struct Saturation {
  std::unique_ptr<solver::Problem> work;  // the problem with the fixed joints' columns removed
  Eigen::VectorXd lo, hi;                 // this cycle's box, physical units
  Eigen::VectorXd value;                  // a fixed joint's command
  Eigen::VectorXd trial;                  // a re-solve's answer (solver units)
  std::vector<BoxBound> lo_kind, hi_kind;
  std::vector<std::uint8_t> fixed;
  // Of the last cycle: joints fixed, re-solves, and the joint that crossed its box the most at
  // the first check with the bound it crossed (stall detection names it), -1 for none.
  int fixed_count = 0, resolves = 0, worst = -1;
  BoxBound worst_kind = BoxBound::Velocity;

  // Blending a run-time change of the tasks (enable, disable, weight, priority) into the
  // command: in the first cycle after it, the difference between the last command and the new
  // solution becomes an offset that fades out (smoothstep) over the changed task's
  // transition_time. The command starts where it was and arrives at the new solution.
  Eigen::VectorXd blend_offset;  // physical units
  double blend_start = 0.0, blend_duration = 0.0;
  double blend_pending = -1.0;  // a change's transition time since the last cycle (< 0: none)
  double blend_factor = 0.0;    // this cycle's share of the offset

  void size(const solver::ProblemLayout& layout) {
    const int n = layout.joints();
    work = std::make_unique<solver::Problem>(layout);
    lo = hi = value = trial = blend_offset = Eigen::VectorXd::Zero(n);
    lo_kind.assign(static_cast<std::size_t>(n), BoxBound::Velocity);
    hi_kind.assign(static_cast<std::size_t>(n), BoxBound::Velocity);
    fixed.assign(static_cast<std::size_t>(n), 0);
  }
};

}  // namespace itasc::runtime
