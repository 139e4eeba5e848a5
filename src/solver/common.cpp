#include "common.hpp"

#include "dense.hpp"

#include <algorithm>
#include <memory>

namespace itasc::solver {

namespace detail {

void size_report(const ProblemLayout& layout, Report& report) {
  const int n = layout.joints();
  report.levels.resize(static_cast<std::size_t>(layout.levels()));
  for (int k = 0; k < layout.levels(); ++k) {
    LevelReport& r = report.levels[static_cast<std::size_t>(k)];
    r.residual = Eigen::VectorXd::Zero(layout.rows(k));
    r.state.assign(static_cast<std::size_t>(layout.rows(k)), RowState::Inactive);
    r.qdot = Eigen::VectorXd::Zero(n);
    r.bound_multiplier = Eigen::VectorXd::Zero(n);
    r.row_multiplier = Eigen::VectorXd::Zero(layout.total_rows());
  }
  report.bounds.assign(static_cast<std::size_t>(n), RowState::Inside);
  report.qdot_start = Eigen::VectorXd::Zero(n);
}

Status check_problem(const ProblemLayout& layout, const Problem& problem,
                     const Eigen::Ref<const Eigen::VectorXd>& qdot) noexcept {
  const int n = layout.joints();
  if (problem.joints() != n || problem.levels() != layout.levels())
    return {StatusCode::InvalidInput, -1,
            "the problem's joints or levels differ from the layout the solver was built for"};
  if (qdot.size() != n)
    return {StatusCode::InvalidInput, -1, "qdot must have one entry per joint"};
  if (problem.joint_weight.size() != n || problem.qdot_min.size() != n ||
      problem.qdot_max.size() != n)
    return {StatusCode::InvalidInput, -1,
            "joint_weight, qdot_min and qdot_max must have one entry per joint"};
  for (int j = 0; j < n; ++j) {
    const double w = problem.joint_weight[j];
    if (!(w > 0.0) || !std::isfinite(w))
      return {StatusCode::InvalidInput, -1, "every joint weight must be finite and > 0"};
    if (std::isnan(problem.qdot_min[j]) || std::isnan(problem.qdot_max[j]))
      return {StatusCode::InvalidInput, -1, "a q̇ bound is NaN"};
  }
  for (int k = 0; k < layout.levels(); ++k) {
    const PriorityLevel& l = problem.level(k);
    const int m = layout.rows(k);
    if (l.A.rows() != m || l.A.cols() != n || l.ydot.size() != m || l.weight.size() != m ||
        l.lower.size() != m || l.upper.size() != m)
      return {StatusCode::InvalidInput, k,
              "a level's A, ydot, weight, lower or upper was resized after setup"};
    if (!any_row_on(l)) continue;  // switched-off rows may hold anything
    // One vectorised pass over the stored matrix (a non-finite entry makes the sum non-finite);
    // rows only if it fails (switched-off rows may hold anything, finite values may overflow).
    const bool a_finite = std::isfinite(l.A.sum());
    for (int i = 0; i < m; ++i) {
      if (!row_on(l, i)) continue;
      const double w = l.weight[i];
      if (!(w >= 0.0) || !std::isfinite(w))
        return {StatusCode::InvalidInput, k, "a row weight is negative, infinite or NaN"};
      if (!a_finite && !l.A.row(i).allFinite())
        return {StatusCode::InvalidInput, k, "a row of A is not finite"};
      if (is_ineq(l, i)) {
        if (std::isnan(l.lower[i]) || std::isnan(l.upper[i]) || l.lower[i] > l.upper[i])
          return {StatusCode::InvalidInput, k, "an inequality row has lower > upper or a NaN bound"};
      } else if (!std::isfinite(l.ydot[i])) {
        return {StatusCode::InvalidInput, k, "an equality row's ydot is not finite"};
      }
    }
  }
  return {};
}

double level_residual_norm(const PriorityLevel& l, const Eigen::Ref<const Eigen::VectorXd>& qdot) noexcept {
  double s = 0.0;
  for (Eigen::Index i = 0; i < l.A.rows(); ++i) {
    if (!row_on(l, static_cast<int>(i))) continue;
    const double v = l.A.row(i).dot(qdot);
    const double r = is_ineq(l, static_cast<int>(i)) ? outside(v, l.lower[i], l.upper[i]) : v - l.ydot[i];
    s += l.weight[i] * r * r;
  }
  return std::sqrt(s);
}

void final_report(const Problem& problem, const Eigen::Ref<const Eigen::VectorXd>& qdot,
                  Report& report) noexcept {
  for (int k = 0; k < problem.levels(); ++k) {
    const PriorityLevel& l = problem.level(k);
    LevelReport& r = report.levels[static_cast<std::size_t>(k)];
    double s = 0.0;
    if (!any_row_on(l)) {  // an idle level (e.g. joint-limit avoidance far from the limits)
      r.residual.setZero();
      std::fill(r.state.begin(), r.state.end(), RowState::Inactive);
      r.residual_norm = 0.0;
      continue;
    }
    r.residual.noalias() = l.A * qdot;  // A q̇ first, one column-major product
    for (Eigen::Index i = 0; i < l.A.rows(); ++i) {
      const auto ii = static_cast<std::size_t>(i);
      if (!row_on(l, static_cast<int>(i))) {
        r.residual[i] = 0.0;
        r.state[ii] = RowState::Inactive;
        continue;
      }
      const double v = r.residual[i];
      if (is_ineq(l, static_cast<int>(i))) {
        r.residual[i] = outside(v, l.lower[i], l.upper[i]);
        r.state[ii] = classify(v, l.lower[i], l.upper[i]);
      } else {
        r.residual[i] = v - l.ydot[i];
        r.state[ii] = RowState::Equality;
      }
      s += l.weight[i] * r.residual[i] * r.residual[i];
    }
    r.residual_norm = std::sqrt(s);
  }
  for (int j = 0; j < problem.joints(); ++j)
    report.bounds[static_cast<std::size_t>(j)] =
        classify(qdot[j], problem.qdot_min[j], problem.qdot_max[j]);
}

}  // namespace detail

std::unique_ptr<Solver> make_solver(std::string_view type, const ProblemLayout& layout) {
  if (type == WdlsSolver::kType) return std::make_unique<WdlsSolver>(layout);
  if (type == HqpSolver::kType) return std::make_unique<HqpSolver>(layout);
  return nullptr;
}

bool pseudo_inverse(const Eigen::Ref<const Eigen::MatrixXd>& M, double threshold,
                    Eigen::Ref<Eigen::MatrixXd> H) noexcept {
  H.setZero();
  const Eigen::Index r = M.rows(), c = M.cols();
  if (c > kPinvMaxCols || r > 64 || H.rows() != c || H.cols() != r) return false;
  if (r >= c && c > 0) {
    // Full column rank, certified from a pivoted QR M Π = Q R (the usual VKC away from its
    // singularities): M⁺ = Π R⁻¹ Qᵀ, row perm[j] of H being (Q [R⁻ᵀ e_j; 0])ᵀ. No SVD.
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 64, kPinvMaxCols> T = M;
    Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kPinvMaxCols, 1> tau(c);
    int perm[kPinvMaxCols];
    double work[dense::triangular_sigma_min_work(kPinvMaxCols)];
    dense::householder_qr(T, tau, perm);
    double sigma = 0.0;
    if (dense::triangular_sigma_min(T.data(), T.outerStride(), static_cast<int>(c), threshold,
                                    work, sigma) &&
        sigma > threshold) {
      double rinv[kPinvMaxCols * kPinvMaxCols], dinv[kPinvMaxCols];  // R⁻¹, packed, upper
      dense::upper_triangular_inverse(T.data(), T.outerStride(), static_cast<int>(c), rinv, dinv);
      double y[64];
      for (Eigen::Index j = 0; j < c; ++j) {
        for (Eigen::Index i = 0; i < r; ++i) y[i] = i >= j && i < c ? rinv[i * c + j] : 0.0;
        dense::apply_q(T, tau, y);
        for (Eigen::Index i = 0; i < r; ++i) H(perm[j], i) = y[i];
      }
      return true;
    }
  }
  // M W = U Σ: H = W Σ⁻¹ Uᵀ = Σ_j w_j (M W)_jᵀ / σ_j² over σ_j > threshold.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 64, kPinvMaxCols> MW = M;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kPinvMaxCols, kPinvMaxCols> W(c, c);
  if (dense::jacobi_svd(MW, W) < 0) return false;
  for (Eigen::Index j = 0; j < c; ++j) {
    const double s2 = MW.col(j).squaredNorm();
    if (std::sqrt(s2) > threshold) H.noalias() += (W.col(j) / s2) * MW.col(j).transpose();
  }
  return true;
}

const std::vector<std::string_view>& solver_types() {
  static const std::vector<std::string_view> types{WdlsSolver::kType, HqpSolver::kType};
  return types;
}

}  // namespace itasc::solver
