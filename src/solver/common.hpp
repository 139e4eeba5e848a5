// Shared by the solvers: report sizing, the final per-row report, input checks.
#pragma once

#include <cmath>

#include "itasc/solver/problem.hpp"
#include "itasc/solver/solver.hpp"

namespace itasc::solver::detail {

inline bool row_on(const PriorityLevel& l, int i) noexcept {
  return l.active[static_cast<std::size_t>(i)] != 0;
}
// Whether any row of the level is switched on.
inline bool any_row_on(const PriorityLevel& l) noexcept {
  for (const auto a : l.active)
    if (a != 0) return true;
  return false;
}
inline bool is_ineq(const PriorityLevel& l, int i) noexcept {
  return l.kind[static_cast<std::size_t>(i)] == RowKind::Inequality;
}

// Signed distance of v outside [lo, hi] (0 inside).
inline double outside(double v, double lo, double hi) noexcept {
  if (v < lo) return v - lo;
  if (v > hi) return v - hi;
  return 0.0;
}

inline double at_tol(double bound) noexcept { return 1e-9 * (1.0 + std::abs(bound)); }

inline RowState classify(double v, double lo, double hi) noexcept {
  if (v < lo - at_tol(lo)) return RowState::BelowLower;
  if (v > hi + at_tol(hi)) return RowState::AboveUpper;
  if (std::isfinite(lo) && v <= lo + at_tol(lo)) return RowState::AtLower;
  if (std::isfinite(hi) && v >= hi - at_tol(hi)) return RowState::AtUpper;
  return RowState::Inside;
}

void size_report(const ProblemLayout& layout, Report& report);

// Checks what the solvers rely on: sizes of the problem against the layout the solver was built
// for, positive finite joint weights, non-negative finite row weights, lower <= upper.
Status check_problem(const ProblemLayout& layout, const Problem& problem,
                     const Eigen::Ref<const Eigen::VectorXd>& qdot) noexcept;

// Residual, state and weighted norm of every row at q̇, and the state of every q̇ bound.
void final_report(const Problem& problem, const Eigen::Ref<const Eigen::VectorXd>& qdot,
                  Report& report) noexcept;

// sqrt(Σ w r²) over the active rows of level k at q̇.
double level_residual_norm(const PriorityLevel& level, const Eigen::Ref<const Eigen::VectorXd>& qdot) noexcept;

}  // namespace itasc::solver::detail
