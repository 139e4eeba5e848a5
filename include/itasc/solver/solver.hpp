// Prioritised velocity solvers. Both take the same Problem, are constructed once from its
// layout (all memory then), and solve() allocates nothing, never throws, and returns a Status.
//
//   WdlsSolver ("iTaSC::WDLSPriorVelSolver"): the original iTaSC algorithm, equality rows only,
//     ignores the q̇ bounds. Fast, smooth, damped near singularities.
//   HqpSolver ("itasc::HQPVelSolver"): strict hierarchy of least-squares levels with equality and
//     inequality rows at any level; q̇ bounds (joint position and velocity limits) are hard.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string_view>
#include <vector>

#include "itasc/solver/problem.hpp"

namespace itasc::solver {

// Where a row or a joint bound ends up after a solve.
enum class RowState : std::uint8_t {
  Inactive,    // block switched off
  Equality,    // an equality row
  Inside,      // inequality satisfied strictly
  AtLower,     // inequality (or q̇ bound) at its lower bound
  AtUpper,     // inequality (or q̇ bound) at its upper bound
  BelowLower,  // violated: A q̇ < lower
  AboveUpper,  // violated: A q̇ > upper
};

struct LevelReport {
  // Per row: A q̇ − ẏ for equality rows, the signed distance outside [lower, upper] for
  // inequality rows (0 inside), 0 for inactive rows. At the final q̇.
  Eigen::VectorXd residual;
  std::vector<RowState> state;
  double residual_norm = 0.0;         // sqrt(Σ weight · residual²) at the final q̇
  double residual_norm_before = 0.0;  // the same at the q̇ the higher levels left to this one
  int dof_available = 0;              // dimension of the null space the higher levels left
  double sigma_min = 0.0;             // WDLS: smallest singular value used by the damping rule
  double damping = 0.0;               // WDLS: λ of this level; HQP: its regularisation weight
  int iterations = 0;                 // HQP: active-set iterations of this level
  StatusCode code = StatusCode::Ok;   // this level's own outcome (the solve reports the first)
  Eigen::VectorXd qdot;               // q̇ after this level (the input of the next one)
  // HQP, for KKT certificates: signed multipliers (> 0 upper, < 0 lower bound active) of the hard
  // constraints of this level: the q̇ bounds, and the inequality rows of higher levels that those
  // levels did not leave violated beyond feasibility_tolerance, a bound the damping left slightly
  // outside relaxed to the value reached (indexed by global row: the rows of all levels stacked
  // in level order).
  Eigen::VectorXd bound_multiplier;
  Eigen::VectorXd row_multiplier;
};

struct Report {
  std::vector<LevelReport> levels;
  std::vector<RowState> bounds;  // per joint, q̇ against [qdot_min, qdot_max] at the final q̇
  Eigen::VectorXd qdot_start;    // HQP: the q̇ bounds' minimum-norm point every level starts from
  int iterations = 0;            // total
};

class Solver {
 public:
  virtual ~Solver() = default;
  // qdot must have problem.joints() entries. The problem must come from the same layout.
  virtual Status solve(const Problem& problem, Eigen::Ref<Eigen::VectorXd> qdot) noexcept = 0;
  virtual const Report& report() const noexcept = 0;
  virtual std::string_view type() const noexcept = 0;
};

struct WdlsOptions {
  double bound_max = 5.75;     // d = 1 / bound_max in the damping rule
  double pinv_threshold = 1e-9;  // singular values of A P below it are not projected out
};

// The original iTaSC's weighted damped least squares, for levels k = 0..N-1 with
// Lq = diag(sqrt(joint_weight)),
// Ly = diag(sqrt(weight)), P = I, q̇ = 0:
//   SVD of Ly A P Lq⁻¹ = U S Vᵀ; ẏc = ẏ − A q̇; λ from σ_min; q̇ += Lq⁻¹ V S(S² + λ²)⁻¹ Uᵀ Ly ẏc;
//   P −= (A P)⁺ (A P) (undamped, thresholded).
// The damping rule, with d = 1 / bound_max: λ = d/2 while σ_min <= d/2, λ = sqrt(σ_min (d − σ_min))
// while σ_min < d, and λ = 0 from σ_min >= d on.
// P is kept as an orthonormal null-space basis, so each level costs an SVD of its rows times the
// remaining freedom only. The hierarchy is exact for uniform joint weights; with other joint
// weights the formula (as the original's) lets lower levels leak into higher ones.
class WdlsSolver final : public Solver {
 public:
  static constexpr std::string_view kType = "iTaSC::WDLSPriorVelSolver";
  explicit WdlsSolver(const ProblemLayout& layout, WdlsOptions options = {});
  ~WdlsSolver() override;
  Status solve(const Problem& problem, Eigen::Ref<Eigen::VectorXd> qdot) noexcept override;
  const Report& report() const noexcept override;
  std::string_view type() const noexcept override { return kType; }
  WdlsOptions& options() noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct HqpOptions {
  // Each level k minimises
  //   ½ Σ_eq w (a q̇ − ẏ)² + ½ Σ_ineq w dist(a q̇, [l, u])² + ½ damping² ‖Lq Δq̇‖²
  // over the q̇ its higher levels allow, with Δq̇ the change this level makes: bounded q̇ at
  // singular configurations (‖Lq Δq̇‖ <= ‖Ly ẏ‖ / (2 damping) for the equality rows). The q̇
  // bounds hold exactly; an inequality row the level starts outside of is met up to the damping's
  // pull (relative ~damping² / weight).
  double damping = 1e-3;
  // A level's inequality rows left outside their bounds by more than this (times 1 + |bound|)
  // make the status InfeasibleAtLevel.
  double feasibility_tolerance = 1e-5;
  double rank_threshold = 1e-9;  // rows fixed by a level are independent above this
  double tolerance = 1e-10;      // primal and dual feasibility of the active set
  int max_iterations = 0;        // per level; 0 = 4 (joints + rows) + 20
  bool warm_start = true;        // start from the previous solve's active sets
};

// Lexicographic cascade (Kanoun et al. 2011, Escande et al. 2014): level k is a strictly convex
// QP over the null space of the rows fixed by the levels above it, with their inequality rows
// (those not left violated beyond feasibility_tolerance; a bound the damping left slightly
// outside relaxed to the value reached) and the q̇ bounds as hard constraints; solved by a
// primal active-set method warm-started from the previous cycle. An inequality row a level
// cannot satisfy is relaxed to its least violation and reported with InfeasibleAtLevel (q̇ is
// still the best effort).
class HqpSolver final : public Solver {
 public:
  static constexpr std::string_view kType = "itasc::HQPVelSolver";
  explicit HqpSolver(const ProblemLayout& layout, HqpOptions options = {});
  ~HqpSolver() override;
  Status solve(const Problem& problem, Eigen::Ref<Eigen::VectorXd> qdot) noexcept override;
  const Report& report() const noexcept override;
  std::string_view type() const noexcept override { return kType; }
  HqpOptions& options() noexcept;
  void reset_warm_start() noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The registry of solver types by the strings models use; nullptr for an unknown type.
std::unique_ptr<Solver> make_solver(std::string_view type, const ProblemLayout& layout);
const std::vector<std::string_view>& solver_types();

// H = M⁺ with the singular values <= threshold dropped (the thresholded pseudo-inverse of a VKC's
// J_f), for M of at most kPinvMaxCols columns: from a pivoted QR where M has full column rank
// with its smallest singular value certified above the threshold, else by a one-sided Jacobi
// SVD. H must be cols x rows.
// Allocation-free; false if M is too large or the SVD did not converge (H is then zero).
inline constexpr int kPinvMaxCols = 8;
bool pseudo_inverse(const Eigen::Ref<const Eigen::MatrixXd>& M, double threshold,
                    Eigen::Ref<Eigen::MatrixXd> H) noexcept;

}  // namespace itasc::solver
