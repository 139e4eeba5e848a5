// WDLS prioritised velocity solver: DESIGN.md section 6, with P represented as P = Z Zᵀ (Z an
// orthonormal basis of the remaining null space). Then Ly A P Lq⁻¹ = (Ly A Z Rᵀ) Qᵀ with
// Lq⁻¹ Z = Q R, so its SVD is that of the m x r matrix B = Ly A Z Rᵀ, and (A P)⁺(A P) projects on
// Z times the row space of A Z: the same numbers as the n x n formulas, at the cost of the
// freedom that is left.
#include <algorithm>
#include <cmath>

#include "common.hpp"
#include "dense.hpp"
#include "itasc/solver/solver.hpp"

namespace itasc::solver {

struct WdlsSolver::Impl {
  ProblemLayout layout;
  WdlsOptions options;
  Report report;
  int n;
  Eigen::MatrixXd Z, Znew, B, AZ, V, V2, Q, R;
  Eigen::VectorXd lq, ly, ydc, sv, sva, coef, t, delta;
  std::vector<int> rows, order;

  Impl(const ProblemLayout& l, WdlsOptions o) : layout(l), options(o), n(l.joints()) {
    const int m = std::max(1, l.max_rows());
    Z.resize(n, n);
    Znew.resize(n, n);
    B.resize(m, n);
    AZ.resize(m, n);
    V.resize(n, n);
    V2.resize(n, n);
    Q.resize(n, n);
    R.resize(n, n);
    lq.resize(n);
    ly.resize(m);
    ydc.resize(m);
    sv.resize(n);
    sva.resize(n);
    coef.resize(n);
    t.resize(n);
    delta.resize(n);
    rows.resize(static_cast<std::size_t>(m));
    order.resize(static_cast<std::size_t>(n));
    detail::size_report(l, report);
  }

  Status solve(const Problem& problem, Eigen::Ref<Eigen::VectorXd> qdot) noexcept;
};

namespace {

// Indices 0..c-1 ordered by decreasing value (insertion sort: c is a joint count).
void order_decreasing(const Eigen::VectorXd& v, int c, std::vector<int>& order) {
  for (int i = 0; i < c; ++i) {
    int j = i;
    while (j > 0 && v[order[static_cast<std::size_t>(j - 1)]] < v[i]) {
      order[static_cast<std::size_t>(j)] = order[static_cast<std::size_t>(j - 1)];
      --j;
    }
    order[static_cast<std::size_t>(j)] = i;
  }
}

}  // namespace

Status WdlsSolver::Impl::solve(const Problem& problem, Eigen::Ref<Eigen::VectorXd> qdot) noexcept {
  if (Status s = detail::check_problem(layout, problem, qdot); !s.ok()) {
    if (qdot.size() == n) qdot.setZero();
    return s;
  }
  const int levels = problem.levels();
  for (int k = 0; k < levels; ++k) {
    const Level& l = problem.level(k);
    for (int i = 0; i < static_cast<int>(l.A.rows()); ++i)
      if (detail::row_on(l, i) && detail::is_ineq(l, i)) {
        qdot.setZero();
        return {StatusCode::NotSupported, k,
                "iTaSC::WDLSPriorVelSolver handles equality rows only; this level has active "
                "inequality rows (use itasc::HQPVelSolver, or switch their block off)"};
      }
  }

  const double d = 1.0 / options.bound_max;
  lq = problem.joint_weight.cwiseSqrt();
  const bool uniform_lq = (lq.array() == lq[0]).all();
  qdot.setZero();
  report.iterations = 0;
  int r = n;            // columns of Z
  bool z_identity = true;
  int last_level = -1;  // the last level with rows: no null space to compute after it
  for (int k = 0; k < levels; ++k) {
    const Level& l = problem.level(k);
    for (int i = 0; i < static_cast<int>(l.A.rows()); ++i)
      if (detail::row_on(l, i)) last_level = k;
  }

  for (int k = 0; k < levels; ++k) {
    const Level& l = problem.level(k);
    LevelReport& rep = report.levels[static_cast<std::size_t>(k)];
    rep.dof_available = r;
    rep.sigma_min = 0.0;
    rep.damping = 0.0;
    int m = 0;
    for (int i = 0; i < static_cast<int>(l.A.rows()); ++i)
      if (detail::row_on(l, i)) rows[static_cast<std::size_t>(m++)] = i;
    if (m == 0 || r == 0) {
      rep.residual_norm_before = detail::level_residual_norm(l, qdot);
      rep.qdot = qdot;
      continue;
    }
    // ẏc = ẏ − A q̇, Ly, and A Z for the active rows.
    bool uniform_ly = true;
    for (int a = 0; a < m; ++a) {
      const int i = rows[static_cast<std::size_t>(a)];
      ydc[a] = l.ydot[i] - l.A.row(i).dot(qdot);
      ly[a] = std::sqrt(l.weight[i]);
      if (ly[a] != ly[0] || ly[a] == 0.0) uniform_ly = false;
      if (z_identity)
        AZ.row(a) = l.A.row(i);
      else
        AZ.row(a).head(r).noalias() = l.A.row(i) * Z.leftCols(r);
    }
    double s = 0.0;
    for (int a = 0; a < m; ++a) s += ly[a] * ly[a] * ydc[a] * ydc[a];
    rep.residual_norm_before = std::sqrt(s);

    // B = Ly A Z Rᵀ with Lq⁻¹ Z = Q R. Uniform Lq = c I: Q = Z, R = I / c. Z = I: Q = I, R = Lq⁻¹.
    auto Bm = B.topLeftCorner(m, r);
    enum class QKind { Z, Identity, Dense } qkind;
    if (uniform_lq) {
      qkind = z_identity ? QKind::Identity : QKind::Z;
      for (int a = 0; a < m; ++a) Bm.row(a) = (ly[a] / lq[0]) * AZ.row(a).head(r);
    } else if (z_identity) {
      qkind = QKind::Identity;
      for (int a = 0; a < m; ++a) Bm.row(a) = ly[a] * AZ.row(a).head(r).cwiseQuotient(lq.transpose());
    } else {
      qkind = QKind::Dense;
      auto W = Q.leftCols(r);
      for (int c = 0; c < r; ++c) W.col(c) = Z.col(c).cwiseQuotient(lq);
      auto Rm = R.topLeftCorner(r, r);
      if (!dense::mgs_qr(W, Rm)) {
        rep.qdot = qdot;
        return {StatusCode::Singular, k, "the weighted null-space basis lost rank"};
      }
      for (int a = 0; a < m; ++a) {
        for (int c = 0; c < r; ++c) {
          double v = 0.0;
          for (int p = c; p < r; ++p) v += AZ(a, p) * Rm(c, p);
          Bm(a, c) = ly[a] * v;
        }
      }
    }
    auto Vm = V.topLeftCorner(r, r);
    const int sweeps = dense::jacobi_svd(Bm, Vm);
    if (sweeps < 0) {
      rep.qdot = qdot;
      return {StatusCode::Singular, k, "the SVD of Ly A P Lq⁻¹ did not converge"};
    }
    report.iterations += sweeps;
    const double frob = Bm.norm();
    for (int c = 0; c < r; ++c) sv[c] = Bm.col(c).norm();
    order_decreasing(sv, r, order);
    // The reference SVD is of the m x n matrix: min(m, n) singular values, of which the ones
    // beyond min(m, r) are exactly zero here.
    const int p = std::min(m, r);
    const double sigma_min = p < std::min(m, n) ? 0.0 : sv[order[static_cast<std::size_t>(p - 1)]];
    double lambda = 0.0;
    if (sigma_min <= d / 2)
      lambda = d / 2;
    else if (sigma_min < d)
      lambda = std::sqrt(sigma_min * (d - sigma_min));
    rep.sigma_min = sigma_min;
    rep.damping = lambda;

    // q̇ += Lq⁻¹ Q Vb diag(1 / (σ² + λ²)) (U Σ)ᵀ Ly ẏc.
    for (int a = 0; a < m; ++a) ydc[a] *= ly[a];
    t.head(r).setZero();
    for (int c = 0; c < p; ++c) {
      const int j = order[static_cast<std::size_t>(c)];
      // Columns at rounding level are zero singular values whose direction is noise (Jacobi does
      // not rotate them): σ/(σ² + λ²) ≈ 0 for them in the exact formula.
      if (sv[j] <= 1e-14 * frob) continue;
      const double den = sv[j] * sv[j] + lambda * lambda;
      const double cj = Bm.col(j).dot(ydc.head(m)) / den;
      t.head(r) += cj * Vm.col(j);
    }
    switch (qkind) {
      case QKind::Identity: delta = t; break;
      case QKind::Z: delta.noalias() = Z.leftCols(r) * t.head(r); break;
      case QKind::Dense: delta.noalias() = Q.leftCols(r) * t.head(r); break;
    }
    qdot += delta.cwiseQuotient(lq);
    rep.qdot = qdot;

    if (k == last_level) continue;
    // P −= (A P)⁺ (A P): keep the directions of Z whose singular value in A Z is <= threshold.
    const double thr = options.pinv_threshold;
    const Eigen::MatrixXd* vn = &V;
    if (uniform_lq && uniform_ly) {
      // B is a multiple of A Z: same right singular vectors, σ(A Z) = σ(B) lq / ly.
      for (int c = 0; c < r; ++c) sva[c] = sv[c] * lq[0] / ly[0];
    } else {
      auto AZm = AZ.topLeftCorner(m, r);
      auto V2m = V2.topLeftCorner(r, r);
      const int sw = dense::jacobi_svd(AZm, V2m);
      if (sw < 0) return {StatusCode::Singular, k, "the SVD of A P did not converge"};
      report.iterations += sw;
      for (int c = 0; c < r; ++c) sva[c] = AZm.col(c).norm();
      vn = &V2;
    }
    int rn = 0;
    for (int c = 0; c < r; ++c) {
      if (sva[c] > thr) continue;
      if (z_identity)
        Znew.col(rn) = vn->col(c).head(n);
      else
        Znew.col(rn).noalias() = Z.leftCols(r) * vn->col(c).head(r);
      ++rn;
    }
    Z.leftCols(rn) = Znew.leftCols(rn);
    r = rn;
    z_identity = false;
  }
  detail::final_report(problem, qdot, report);
  return {};
}

WdlsSolver::WdlsSolver(const ProblemLayout& layout, WdlsOptions options)
    : impl_(std::make_unique<Impl>(layout, options)) {}
WdlsSolver::~WdlsSolver() = default;
Status WdlsSolver::solve(const Problem& problem, Eigen::Ref<Eigen::VectorXd> qdot) noexcept {
  return impl_->solve(problem, qdot);
}
const Report& WdlsSolver::report() const noexcept { return impl_->report; }
WdlsOptions& WdlsSolver::options() noexcept { return impl_->options; }

}  // namespace itasc::solver
