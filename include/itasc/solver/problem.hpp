// The solver intermediate representation: every solver backend consumes the same Problem.
//
// Setup (allocates):
//   ProblemLayout layout(/*joints=*/8, /*levels=*/2);
//   const int grip = layout.add_block("pull_drawer_handle", 0, 6, RowKind::Equality);
//   const int post = layout.add_block("keep_joint_config", 1, 8, RowKind::Equality);
//   Problem problem(layout);
// Every cycle (allocates nothing):
//   problem.A(grip) = ...; problem.ydot(grip) = ...; problem.weight(post).setConstant(0.1);
//   set_joint_bounds(problem, q, limits, dt);
//   Status s = solver.solve(problem, qdot);
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace itasc::solver {

// Equality rows ask A q̇ = ẏ; inequality rows ask lower <= A q̇ <= upper (either side may be
// infinite). A row's kind is fixed at setup.
enum class RowKind : std::uint8_t { Equality, Inequality };

// What a solve achieved. `reason` always points to static text (safe to keep, no allocation).
enum class StatusCode : std::uint8_t {
  Ok,
  InfeasibleAtLevel,  // q̇ is the best effort: it minimises the violation at `level`
  MaxIterations,      // q̇ is feasible for the hard bounds but not optimal at `level`
  Singular,           // a factorisation broke down at `level`; q̇ is the last good one
  NotSupported,       // the solver cannot handle this problem (e.g. WDLS given inequalities)
  InvalidInput,       // a size, a weight or a bound is wrong; q̇ is zero
};

struct [[nodiscard]] Status {
  StatusCode code = StatusCode::Ok;
  int level = -1;  // the level concerned (0 = highest priority), -1 for none
  std::string_view reason = "ok";
  bool ok() const noexcept { return code == StatusCode::Ok; }
};

std::string_view to_string(StatusCode code) noexcept;

// A named, contiguous group of rows inside one level: usually one task's constraint controller.
struct RowBlock {
  std::string name;
  int level = 0;   // 0 = highest priority
  int offset = 0;  // first row inside its level
  int rows = 0;
  RowKind kind = RowKind::Equality;
};

// The sizes, fixed at setup: joints, levels and the row blocks of each level.
class ProblemLayout {
 public:
  ProblemLayout(int joints, int levels);

  // Appends `rows` rows at the end of `level`; returns the block id used by Problem. Throws
  // std::invalid_argument (setup time only) with the expected and the received value.
  int add_block(std::string name, int level, int rows, RowKind kind);

  int joints() const noexcept { return joints_; }
  int levels() const noexcept { return static_cast<int>(level_rows_.size()); }
  int rows(int level) const { return level_rows_.at(static_cast<std::size_t>(level)); }
  int total_rows() const noexcept;
  int max_rows() const noexcept;  // the largest level
  const std::vector<RowBlock>& blocks() const noexcept { return blocks_; }
  const RowBlock& block(int id) const { return blocks_.at(static_cast<std::size_t>(id)); }
  std::optional<int> find(std::string_view name) const;

 private:
  int joints_;
  std::vector<int> level_rows_;
  std::vector<RowBlock> blocks_;
};

// One priority level: its rows stacked in block order.
struct PriorityLevel {
  Eigen::MatrixXd A;       // rows x joints
  Eigen::VectorXd ydot;    // equality rows: desired A q̇
  Eigen::VectorXd lower;   // inequality rows: bounds on A q̇ (±infinity allowed)
  Eigen::VectorXd upper;
  Eigen::VectorXd weight;  // per-row output weight >= 0 (Wy = diag(weight))
  std::vector<RowKind> kind;
  std::vector<std::uint8_t> active;  // per row, mirrors the block's active flag
};

// The preallocated matrices a cycle fills in place. Defaults: A = 0, ẏ = 0, weights 1,
// inequality bounds ±inf, all blocks active, joint weights 1, q̇ bounds ±inf.
class Problem {
 public:
  explicit Problem(const ProblemLayout& layout);

  const ProblemLayout& layout() const noexcept { return layout_; }
  int joints() const noexcept { return layout_.joints(); }
  int levels() const noexcept { return layout_.levels(); }
  PriorityLevel& level(int k) { return levels_[static_cast<std::size_t>(k)]; }
  const PriorityLevel& level(int k) const { return levels_[static_cast<std::size_t>(k)]; }

  // In-place views of one block's rows.
  Eigen::Block<Eigen::MatrixXd> A(int block);
  Eigen::VectorBlock<Eigen::VectorXd> ydot(int block);
  Eigen::VectorBlock<Eigen::VectorXd> lower(int block);
  Eigen::VectorBlock<Eigen::VectorXd> upper(int block);
  Eigen::VectorBlock<Eigen::VectorXd> weight(int block);

  // An inactive block's rows are ignored by every solver (no reallocation). Weight 0 keeps the
  // rows in the problem: WDLS (as the original iTaSC) still spends their null space on them.
  void set_active(int block, bool active) noexcept;
  bool active(int block) const noexcept;

  Eigen::VectorXd joint_weight;  // Wq = diag(joint_weight), every entry > 0
  Eigen::VectorXd qdot_min;      // hard bounds on q̇ (HQP); WDLS ignores them
  Eigen::VectorXd qdot_max;

 private:
  ProblemLayout layout_;
  std::vector<PriorityLevel> levels_;
  std::vector<std::uint8_t> block_active_;
};

// Joint limits as the robot model gives them. Missing limits are ±infinity.
struct JointLimits {
  Eigen::VectorXd q_min, q_max;  // position limits
  Eigen::VectorXd qdot_max;      // velocity limits (> 0), symmetric
  double margin = 0.0;           // keep this far (rad or m) inside the position limits
  double gain = 1.0;             // fraction of the remaining distance allowed per cycle, in (0, 1]
};

// Fills problem.qdot_min/qdot_max with the intersection of the velocity limits and
//   gain * (q_min + margin - q) / dt <= q̇ <= gain * (q_max - margin - q) / dt.
// A joint already beyond a limit (or inside the margin) gets a bound that moves it back, at most
// at its velocity limit; when the margins leave no room the bounds meet at the nearest
// admissible velocity, so the result never has lower > upper. Allocates nothing.
Status set_joint_bounds(Problem& problem, const Eigen::Ref<const Eigen::VectorXd>& q,
                        const JointLimits& limits, double dt) noexcept;

}  // namespace itasc::solver
