#include "itasc/solver/problem.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace itasc::solver {

std::string_view to_string(StatusCode code) noexcept {
  switch (code) {
    case StatusCode::Ok: return "ok";
    case StatusCode::InfeasibleAtLevel: return "infeasible at level";
    case StatusCode::MaxIterations: return "max iterations";
    case StatusCode::Singular: return "singular";
    case StatusCode::NotSupported: return "not supported";
    case StatusCode::InvalidInput: return "invalid input";
  }
  return "unknown";
}

ProblemLayout::ProblemLayout(int joints, int levels) : joints_(joints) {
  if (joints <= 0)
    throw std::invalid_argument("ProblemLayout: expected at least 1 joint, got " +
                                std::to_string(joints));
  if (levels <= 0)
    throw std::invalid_argument("ProblemLayout: expected at least 1 priority level, got " +
                                std::to_string(levels));
  level_rows_.assign(static_cast<std::size_t>(levels), 0);
}

int ProblemLayout::add_block(std::string name, int level, int rows, RowKind kind) {
  if (level < 0 || level >= levels())
    throw std::invalid_argument("ProblemLayout::add_block(\"" + name + "\"): expected a level in [0, " +
                                std::to_string(levels() - 1) + "], got " + std::to_string(level));
  if (rows <= 0)
    throw std::invalid_argument("ProblemLayout::add_block(\"" + name +
                                "\"): expected at least 1 row, got " + std::to_string(rows));
  if (find(name))
    throw std::invalid_argument("ProblemLayout::add_block: a block named \"" + name +
                                "\" already exists");
  auto& used = level_rows_[static_cast<std::size_t>(level)];
  blocks_.push_back(RowBlock{std::move(name), level, used, rows, kind});
  used += rows;
  return static_cast<int>(blocks_.size()) - 1;
}

int ProblemLayout::total_rows() const noexcept {
  int t = 0;
  for (int r : level_rows_) t += r;
  return t;
}

int ProblemLayout::max_rows() const noexcept {
  int m = 0;
  for (int r : level_rows_) m = std::max(m, r);
  return m;
}

std::optional<int> ProblemLayout::find(std::string_view name) const {
  for (std::size_t i = 0; i < blocks_.size(); ++i)
    if (blocks_[i].name == name) return static_cast<int>(i);
  return std::nullopt;
}

Problem::Problem(const ProblemLayout& layout) : layout_(layout) {
  const int n = layout.joints();
  const double inf = std::numeric_limits<double>::infinity();
  levels_.resize(static_cast<std::size_t>(layout.levels()));
  for (int k = 0; k < layout.levels(); ++k) {
    PriorityLevel& l = levels_[static_cast<std::size_t>(k)];
    const int m = layout.rows(k);
    l.A = Eigen::MatrixXd::Zero(m, n);
    l.ydot = Eigen::VectorXd::Zero(m);
    l.lower = Eigen::VectorXd::Constant(m, -inf);
    l.upper = Eigen::VectorXd::Constant(m, inf);
    l.weight = Eigen::VectorXd::Ones(m);
    l.kind.assign(static_cast<std::size_t>(m), RowKind::Equality);
    l.active.assign(static_cast<std::size_t>(m), 1);
  }
  for (const RowBlock& b : layout.blocks())
    for (int i = 0; i < b.rows; ++i)
      levels_[static_cast<std::size_t>(b.level)].kind[static_cast<std::size_t>(b.offset + i)] = b.kind;
  block_active_.assign(layout.blocks().size(), 1);
  joint_weight = Eigen::VectorXd::Ones(n);
  qdot_min = Eigen::VectorXd::Constant(n, -inf);
  qdot_max = Eigen::VectorXd::Constant(n, inf);
}

Eigen::Block<Eigen::MatrixXd> Problem::A(int block) {
  const RowBlock& b = layout_.block(block);
  return level(b.level).A.middleRows(b.offset, b.rows);
}
Eigen::VectorBlock<Eigen::VectorXd> Problem::ydot(int block) {
  const RowBlock& b = layout_.block(block);
  return level(b.level).ydot.segment(b.offset, b.rows);
}
Eigen::VectorBlock<Eigen::VectorXd> Problem::lower(int block) {
  const RowBlock& b = layout_.block(block);
  return level(b.level).lower.segment(b.offset, b.rows);
}
Eigen::VectorBlock<Eigen::VectorXd> Problem::upper(int block) {
  const RowBlock& b = layout_.block(block);
  return level(b.level).upper.segment(b.offset, b.rows);
}
Eigen::VectorBlock<Eigen::VectorXd> Problem::weight(int block) {
  const RowBlock& b = layout_.block(block);
  return level(b.level).weight.segment(b.offset, b.rows);
}

void Problem::set_active(int block, bool on) noexcept {
  if (block < 0 || block >= static_cast<int>(block_active_.size())) return;
  block_active_[static_cast<std::size_t>(block)] = on ? 1 : 0;
  const RowBlock& b = layout_.blocks()[static_cast<std::size_t>(block)];
  auto& act = levels_[static_cast<std::size_t>(b.level)].active;
  for (int i = 0; i < b.rows; ++i) act[static_cast<std::size_t>(b.offset + i)] = on ? 1 : 0;
}

bool Problem::active(int block) const noexcept {
  if (block < 0 || block >= static_cast<int>(block_active_.size())) return false;
  return block_active_[static_cast<std::size_t>(block)] != 0;
}

Status set_joint_bounds(Problem& problem, const Eigen::Ref<const Eigen::VectorXd>& q,
                        const JointLimits& limits, double dt) noexcept {
  const int n = problem.joints();
  if (q.size() != n || limits.q_min.size() != n || limits.q_max.size() != n ||
      limits.qdot_max.size() != n)
    return {StatusCode::InvalidInput, -1,
            "set_joint_bounds: q, q_min, q_max and qdot_max must have one entry per joint"};
  if (!(dt > 0.0)) return {StatusCode::InvalidInput, -1, "set_joint_bounds: dt must be > 0"};
  if (!(limits.gain > 0.0 && limits.gain <= 1.0))
    return {StatusCode::InvalidInput, -1, "set_joint_bounds: gain must be in (0, 1]"};
  if (!(limits.margin >= 0.0))
    return {StatusCode::InvalidInput, -1, "set_joint_bounds: margin must be >= 0"};
  const double inf = std::numeric_limits<double>::infinity();
  for (int j = 0; j < n; ++j) {
    const double v = limits.qdot_max[j];
    if (!(v > 0.0) || !(limits.q_min[j] <= limits.q_max[j]) || std::isnan(q[j]))
      return {StatusCode::InvalidInput, -1,
              "set_joint_bounds: a joint has qdot_max <= 0, q_min > q_max or a NaN position"};
    const double lo_p = std::isfinite(limits.q_min[j])
                            ? limits.gain * (limits.q_min[j] + limits.margin - q[j]) / dt
                            : -inf;
    const double hi_p = std::isfinite(limits.q_max[j])
                            ? limits.gain * (limits.q_max[j] - limits.margin - q[j]) / dt
                            : inf;
    double lo = std::clamp(lo_p, -v, v);
    double hi = std::clamp(hi_p, -v, v);
    if (lo > hi) lo = hi = std::clamp(0.5 * (lo_p + hi_p), -v, v);  // margins overlap
    problem.qdot_min[j] = lo;
    problem.qdot_max[j] = hi;
  }
  return {};
}

}  // namespace itasc::solver
