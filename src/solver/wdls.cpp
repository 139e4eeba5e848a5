// WDLS prioritised velocity solver (the formulas of WdlsSolver in solver.hpp), with P represented
// as P = Z Zᵀ (Z an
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

namespace {

// SVD of an m x r matrix B by a pivoted Householder QR of its tall orientation and one-sided
// Jacobi sweeps on a k x k triangular factor, k = min(m, r): a rotation then costs O(k), not
// O(max(m, r)), and the sweeps converge sooner on a graded factor (Drmač and Veselić's
// preconditioning). Written B = Lo X̃ᵀ Roᵀ with Lo, Ro orthogonal:
//   wide (m <= r): Bᵀ Π = Q R, then Rᵀ P₂ = Q₂ R₂: B = Π Q₂ R₂ P₂ᵀ Qᵀ, X = R₂ᵀ;
//   tall: B Π = Q R: B = Q R Πᵀ, X = Rᵀ.
// The sweeps turn X into X W = U_X Σ, so B's right singular vectors are Ro U_X (free: the
// columns of X) and its left ones Lo W. What a WDLS level needs (the damped solve with one
// right-hand side and, at full rank, the null space) then follows without forming W: Loᵀ y
// rides along as an extra row of X and becomes Wᵀ Loᵀ y. Only a rank-deficient level that is
// not the last one needs accurate null directions, from a second, accumulating run.
struct QrSvd {
  Eigen::MatrixXd T, T2, F, W;
  Eigen::VectorXd tau, tau2, sv, x, tc, work;
  std::vector<int> perm, perm2;
  int m = 0, r = 0, k = 0;
  bool wide = true;
  double frob = 0.0;

  QrSvd(int max_m, int n) {
    const int s = std::max(max_m, n);
    T.resize(s, s);
    T2.resize(s, s);
    tau2.resize(s);
    perm2.resize(static_cast<std::size_t>(s));
    F.resize(s + 1, s);
    W.resize(s, s);
    work.resize(dense::triangular_sigma_min_work(s));
    tau.resize(s);
    sv.resize(s);
    x.resize(s);
    tc.resize(s);
    perm.resize(static_cast<std::size_t>(s));
  }

  int rows() const noexcept { return wide ? r : m; }

  // The QR of B's tall orientation, the first step of both paths.
  void qr(const Eigen::Ref<const Eigen::MatrixXd>& B, double scale = 1.0,
          bool pivot = true) noexcept {
    m = static_cast<int>(B.rows());
    r = static_cast<int>(B.cols());
    wide = m <= r;
    k = std::min(m, r);
    auto Tm = T.topLeftCorner(rows(), k);
    if (wide)
      Tm = scale * B.transpose();
    else
      Tm = scale * B;
    dense::householder_qr(Tm, tau.head(k), perm.data(), pivot);
  }

  // B = qr() then the sweeps; y (m entries, or null) is the right-hand side damped_solve() will
  // use. Returns the Jacobi sweeps, or a negative number without convergence.
  int compute(const Eigen::Ref<const Eigen::MatrixXd>& B, const double* y) noexcept {
    qr(B);
    return sweeps(y);
  }
  int sweeps(const double* y) noexcept {
    auto Tm = T.topLeftCorner(rows(), k);
    auto Fm = F.topLeftCorner(k + 1, k);
    if (wide) {
      auto R2 = T2.topLeftCorner(k, k);
      for (int j = 0; j < k; ++j)
        for (int i = 0; i < k; ++i) R2(i, j) = i >= j ? Tm(j, i) : 0.0;
      dense::householder_qr(R2, tau2.head(k), perm2.data());
      for (int j = 0; j < k; ++j)
        for (int i = 0; i < k; ++i) Fm(i, j) = i >= j ? R2(j, i) : 0.0;
    } else {
      for (int j = 0; j < k; ++j)
        for (int i = 0; i < k; ++i) Fm(i, j) = i >= j ? Tm(j, i) : 0.0;
    }
    if (y != nullptr) {
      auto xs = x.head(m);
      if (wide) {
        for (int i = 0; i < k; ++i) xs[i] = y[perm[static_cast<std::size_t>(i)]];
        dense::apply_qt(T2.topLeftCorner(k, k), tau2.head(k), xs.data());
      } else {
        for (int i = 0; i < m; ++i) xs[i] = y[i];
        dense::apply_qt(Tm, tau.head(k), xs.data());
      }
      for (int i = 0; i < k; ++i) Fm(k, i) = xs[i];
    } else {
      Fm.row(k).setZero();
    }
    const int sweeps = dense::jacobi_svd_carry(Fm, k);
    frob = Fm.topRows(k).norm();
    for (int j = 0; j < k; ++j) sv[j] = Fm.col(j).head(k).norm();
    return sweeps;
  }

  // B's smallest singular value from the k x k factor R of qr() alone, without sweeps:
  // σ_min(R)² = 1 / θ, θ the largest eigenvalue of K = R⁻¹ R⁻ᵀ, certified to 1e-14. False when
  // a pivot of R is at or below `floor` (σ_min is then too) or the bound does not close (the
  // two smallest singular values nearly equal and not isolated): the sweeps decide those.
  bool certified_sigma_min(double floor, double& sigma) noexcept {
    return dense::triangular_sigma_min(T.data(), T.outerStride(), k, floor, work.data(), sigma);
  }

  // t (r entries) = the damped pseudo-inverse of B applied to y, from qr()'s factor alone:
  // the same Tikhonov solution V diag(σ / (σ² + λ²)) Uᵀ y as damped_solve(), as the least
  // squares problem it is (wide, B = Π Rᵀ Qᵀ: t = Q u, u = argmin ‖Rᵀ u − Πᵀ y‖² + λ²‖u‖²;
  // tall, B = Q R Πᵀ: t = Π v, v = argmin ‖R v − Qᵀ y‖² + λ²‖v‖²). Full rank only; sigma is
  // R's smallest singular value. Undamped: a triangular solve. Damped: the corrected
  // semi-normal equations, accurate while N = RᵀR + λ²I is well conditioned, which the damping
  // zone ensures unless R is badly scaled (σ_min² + λ² >= d² / 4 there); false otherwise.
  bool factor_solve(const double* y, double lambda, double sigma,
                    Eigen::Ref<Eigen::VectorXd> t) noexcept {
    auto Tm = T.topLeftCorner(rows(), k);
    auto b = tc.head(k);
    if (lambda > 0.0) {
      double f2 = 0.0;
      for (int j = 0; j < k; ++j)
        for (int i = 0; i <= j; ++i) f2 += Tm(i, j) * Tm(i, j);
      if (!(f2 + lambda * lambda <= 1e6 * (sigma * sigma + lambda * lambda))) return false;
    }
    if (wide) {
      auto w = x.head(k);
      for (int i = 0; i < k; ++i) w[i] = y[perm[static_cast<std::size_t>(i)]];
      if (lambda > 0.0) {
        if (!dense::tikhonov_csne(T.data(), T.outerStride(), k, true, lambda, w.data(), b.data(),
                                  work.data()))
          return false;
      } else {
        for (int i = 0; i < k; ++i) {  // Rᵀ u = w
          double v = w[i];
          for (int p = 0; p < i; ++p) v -= Tm(p, i) * b[p];
          b[i] = v / Tm(i, i);
        }
      }
      auto xs = x.head(r);
      xs.head(k) = b;
      xs.tail(r - k).setZero();
      dense::apply_q(Tm, tau.head(k), xs.data());
      t.head(r) = xs;
    } else {
      auto xs = x.head(m);
      for (int i = 0; i < m; ++i) xs[i] = y[i];
      dense::apply_qt(Tm, tau.head(k), xs.data());
      if (lambda > 0.0) {
        if (!dense::tikhonov_csne(T.data(), T.outerStride(), k, false, lambda, xs.data(),
                                  b.data(), work.data()))
          return false;
      } else {
        for (int i = k - 1; i >= 0; --i) {  // R v = Qᵀ y
          double v = xs[i];
          for (int p = i + 1; p < k; ++p) v -= Tm(i, p) * b[p];
          b[i] = v / Tm(i, i);
        }
      }
      for (int i = 0; i < k; ++i) t[perm[static_cast<std::size_t>(i)]] = b[i];
    }
    return true;
  }

  // t (r entries) = V diag(σ / (σ² + λ²)) Uᵀ y: the damped pseudo-inverse of B applied to the y
  // given to compute(). Columns at rounding level are zero singular values whose direction is
  // noise (Jacobi does not rotate them): σ/(σ² + λ²) ≈ 0 for them in the exact formula.
  void damped_solve(double lambda, Eigen::Ref<Eigen::VectorXd> t) noexcept {
    auto c = tc.head(k);
    c.setZero();
    for (int j = 0; j < k; ++j) {
      if (sv[j] <= 1e-14 * frob) continue;
      c += (F(k, j) / (sv[j] * sv[j] + lambda * lambda)) * F.col(j).head(k);
    }
    if (wide) {
      auto xs = x.head(r);
      for (int i = 0; i < k; ++i) xs[perm2[static_cast<std::size_t>(i)]] = c[i];
      xs.tail(r - k).setZero();
      dense::apply_q(T.topLeftCorner(r, k), tau.head(k), xs.data());
      t.head(r) = xs;
    } else {
      for (int i = 0; i < k; ++i) t[perm[static_cast<std::size_t>(i)]] = c[i];
    }
  }

  // Orthonormal basis of the null space of B within span(Z) (Z: n x r, the identity when
  // z_identity), as the right singular vectors whose singular value times `scale` is <= thr,
  // into Znew; returns the number of columns, or -1 if the accumulating sweeps did not converge.
  int null_space(bool full_rank, double scale, double thr, bool z_identity,
                 const Eigen::MatrixXd& Z, Eigen::MatrixXd& Znew, int& sweeps) noexcept {
    auto put = [&](int col, const Eigen::Ref<const Eigen::VectorXd>& v) {
      if (z_identity)
        Znew.col(col) = v;
      else
        Znew.col(col).noalias() = Z.leftCols(r) * v;
    };
    sweeps = 0;
    auto xs = x.head(r);
    int rn = 0;
    if (full_rank && !z_identity && wide && r > k) {
      // Z Q e_i for i >= k: Z times the reflectors from the right (k rank-1 updates of Z
      // instead of r − k products Z (Q e_i)).
      auto Wm = Znew.leftCols(r);
      const Eigen::Index nz = Z.rows();
      Wm = Z.leftCols(r);
      for (int j = 0; j < k; ++j) {
        const double tj = tau[j];
        if (tj == 0.0) continue;
        const double* v = T.col(j).data() + j;  // v[0] = 1 implicit
        auto w = x.head(nz);
        w = Wm.col(j);
        for (int i = 1; i < r - j; ++i) w.noalias() += v[i] * Wm.col(j + i);
        w *= tj;
        Wm.col(j) -= w;
        for (int i = 1; i < r - j; ++i) Wm.col(j + i) -= v[i] * w;
      }
      for (int i = k; i < r; ++i) Znew.col(i - k) = Znew.col(i);
      return r - k;
    }
    if (full_rank) {  // wide: the directions Q e_i beyond the k rows; tall: none
      for (int i = k; i < r; ++i) {
        xs.setZero();
        xs[i] = 1.0;
        // A joint no row of this level moves (a zero row of Bᵀ, e.g. the other arm) stays zero
        // in every reflector: Q e_i = e_i.
        if (!T.row(i).head(k).isZero(0.0)) dense::apply_q(T.topLeftCorner(r, k), tau.head(k), xs.data());
        put(rn++, xs);
      }
      return rn;
    }
    // Accurate directions for the small singular values: sweeps on Fᵀ, whose accumulated
    // rotations are F's left singular vectors (wide: V_B = Q [W; 0]; tall: V_B = Π W).
    auto Tm = T.topLeftCorner(rows(), k);
    auto G = F.topLeftCorner(k, k);
    for (int j = 0; j < k; ++j)
      for (int i = 0; i < k; ++i) G(i, j) = wide ? (i >= j ? Tm(j, i) : 0.0) : (i <= j ? Tm(i, j) : 0.0);
    auto Wm = W.topLeftCorner(k, k);
    sweeps = dense::jacobi_svd(G, Wm);
    if (sweeps < 0) return -1;
    for (int j = 0; j < k; ++j) {
      if (G.col(j).norm() * scale > thr) continue;
      if (wide) {
        xs.head(k) = Wm.col(j);
        xs.tail(r - k).setZero();
        dense::apply_q(Tm, tau.head(k), xs.data());
      } else {
        for (int i = 0; i < k; ++i) xs[perm[static_cast<std::size_t>(i)]] = Wm(i, j);
      }
      put(rn++, xs);
    }
    if (wide) {
      for (int i = k; i < r; ++i) {
        xs.setZero();
        xs[i] = 1.0;
        dense::apply_q(Tm, tau.head(k), xs.data());
        put(rn++, xs);
      }
    }
    return rn;
  }
};

// The damping rule (WdlsSolver in solver.hpp): λ from σ_min and d = 1 / bound_max.
double damping(double sigma_min, double d) noexcept {
  if (sigma_min <= d / 2) return d / 2;
  if (sigma_min < d) return std::sqrt(sigma_min * (d - sigma_min));
  return 0.0;
}

}  // namespace

struct WdlsSolver::Impl {
  ProblemLayout layout;
  WdlsOptions options;
  Report report;
  int n;
  Eigen::MatrixXd Z, Znew, B, AZ, Q, R;
  Eigen::VectorXd lq, ly, ydc, t, delta;
  std::vector<int> rows;
  QrSvd svd, svd2;

  Impl(const ProblemLayout& l, WdlsOptions o)
      : layout(l), options(o), n(l.joints()), svd(std::max(1, l.max_rows()), l.joints()),
        svd2(std::max(1, l.max_rows()), l.joints()) {
    const int m = std::max(1, l.max_rows());
    Z.resize(n, n);
    Znew.resize(n, n);
    B.resize(m, n);
    AZ.resize(m, n);
    Q.resize(n, n);
    R.resize(n, n);
    lq.resize(n);
    ly.resize(m);
    ydc.resize(m);
    t.resize(n);
    delta.resize(n);
    rows.resize(static_cast<std::size_t>(m));
    unit_col.resize(static_cast<std::size_t>(n));
    rest_rows.resize(static_cast<std::size_t>(std::max(m, n)));
    rest_cols.resize(static_cast<std::size_t>(n));
    unit_flag.resize(static_cast<std::size_t>(n));
    sel_col.resize(static_cast<std::size_t>(m));
    row_of_joint.resize(static_cast<std::size_t>(n));
    sel_gain.resize(m);
    yb.resize(std::max(m, n));
    tb.resize(n);
    detail::size_report(l, report);
  }

  Status solve(const Problem& problem, Eigen::Ref<Eigen::VectorXd> qdot) noexcept;

  // Whether every active row (rows[0..m)) of l.A has a single nonzero, in distinct columns:
  // sel_col, sel_gain. Reads each active row once.
  bool selection(const PriorityLevel& l, int m) noexcept {
    std::fill(row_of_joint.begin(), row_of_joint.end(), -1);
    for (int a = 0; a < m; ++a) {
      const int i = rows[static_cast<std::size_t>(a)];
      int at = -1, nonzero = 0;
      for (int j = 0; j < n; ++j)
        if (l.A(i, j) != 0.0) ++nonzero, at = j;
      if (nonzero != 1 || row_of_joint[static_cast<std::size_t>(at)] >= 0) return false;
      row_of_joint[static_cast<std::size_t>(at)] = a;
      sel_col[static_cast<std::size_t>(a)] = at;
      sel_gain[a] = l.A(i, at);
    }
    return true;
  }

  // The last level a selection (see selection()), B = (ly / lq) diag(g) Z(j, :): q̇ += Z t / lq
  // with t the Tikhonov solution of B t ≈ ly ẏc (λ given), split along the unit columns of Z.
  // ydc holds ẏc on entry. False (nothing changed) when no unit column decouples or the rest
  // needs the general path.
  bool decoupled_last_level(int m, double ly0, double lq0, double lambda, int r,
                            Eigen::Ref<Eigen::VectorXd> qdot) noexcept {
    int u = 0;
    for (int j = 0; j < n; ++j) unit_col[static_cast<std::size_t>(j)] = -1;
    std::fill(unit_flag.begin(), unit_flag.end(), false);
    for (int c = 0; c < r; ++c) {
      const double* z = Z.col(c).data();
      int at = -1, nonzero = 0;
      for (int j = 0; j < n; ++j)
        if (z[j] != 0.0) ++nonzero, at = j;
      if (nonzero != 1 || std::abs(z[at]) != 1.0) continue;
      bool alone = true;  // row `at` of Z is zero in the other columns
      for (int c2 = 0; c2 < r; ++c2) alone = alone && (c2 == c || Z(at, c2) == 0.0);
      if (!alone) continue;
      unit_col[static_cast<std::size_t>(at)] = c;
      unit_flag[static_cast<std::size_t>(c)] = true;
      ++u;
    }
    if (u == 0) return false;
    const double f = ly0 / lq0;
    int mr = 0, cr = 0;
    for (int a = 0; a < m; ++a)
      if (unit_col[static_cast<std::size_t>(sel_col[static_cast<std::size_t>(a)])] < 0)
        rest_rows[static_cast<std::size_t>(mr++)] = a;
    for (int c = 0; c < r; ++c)
      if (!unit_flag[static_cast<std::size_t>(c)]) rest_cols[static_cast<std::size_t>(cr++)] = c;
    if (cr > 0) {
      if (mr == 0) {
        for (int b = 0; b < cr; ++b) t[rest_cols[static_cast<std::size_t>(b)]] = 0.0;
      } else {
        auto Bs = B.topLeftCorner(mr, cr);
        for (int b = 0; b < cr; ++b)
          for (int a = 0; a < mr; ++a) {
            const int ra = rest_rows[static_cast<std::size_t>(a)];
            Bs(a, b) = f * sel_gain[ra] *
                       Z(sel_col[static_cast<std::size_t>(ra)], rest_cols[static_cast<std::size_t>(b)]);
          }
        for (int a = 0; a < mr; ++a) yb[a] = ly0 * ydc[rest_rows[static_cast<std::size_t>(a)]];
        svd.qr(Bs);
        if (!svd.factor_solve(yb.data(), lambda, 0.0, tb)) return false;
        for (int b = 0; b < cr; ++b) t[rest_cols[static_cast<std::size_t>(b)]] = tb[b];
      }
    }
    for (int j = 0; j < n; ++j) {
      const int c = unit_col[static_cast<std::size_t>(j)];
      if (c < 0) continue;
      const int a = row_of_joint[static_cast<std::size_t>(j)];
      if (a < 0) {  // no row on this joint: a zero column of B
        t[c] = 0.0;
        continue;
      }
      const double bj = f * sel_gain[a] * Z(j, c);
      t[c] = bj * (ly0 * ydc[a]) / (bj * bj + lambda * lambda);
    }
    delta.noalias() = Z.leftCols(r) * t.head(r);
    qdot += delta / lq0;
    return true;
  }
  std::vector<int> unit_col, rest_rows, rest_cols, sel_col, row_of_joint;
  std::vector<bool> unit_flag;
  Eigen::VectorXd yb, tb, sel_gain;
};

Status WdlsSolver::Impl::solve(const Problem& problem, Eigen::Ref<Eigen::VectorXd> qdot) noexcept {
  if (Status s = detail::check_problem(layout, problem, qdot); !s.ok()) {
    if (qdot.size() == n) qdot.setZero();
    return s;
  }
  const int levels = problem.levels();
  for (int k = 0; k < levels; ++k) {
    const PriorityLevel& l = problem.level(k);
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
  for (int k = 0; k < levels; ++k)
    if (detail::any_row_on(problem.level(k))) last_level = k;

  for (int k = 0; k < levels; ++k) {
    const PriorityLevel& l = problem.level(k);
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
    // ẏc = ẏ − A q̇ and Ly for the active rows (whole-matrix products when all are on).
    const bool all_on = m == static_cast<int>(l.A.rows());
    if (z_identity) {  // no level has moved q̇ yet: it is still 0
      for (int a = 0; a < m; ++a) ydc[a] = l.ydot[rows[static_cast<std::size_t>(a)]];
    } else if (all_on) {
      ydc.head(m).noalias() = l.ydot - l.A * qdot;
    } else {
      for (int a = 0; a < m; ++a) {
        const int i = rows[static_cast<std::size_t>(a)];
        ydc[a] = l.ydot[i] - l.A.row(i).dot(qdot);
      }
    }
    bool uniform_ly = true;
    for (int a = 0; a < m; ++a) {
      const double w = l.weight[rows[static_cast<std::size_t>(a)]];
      ly[a] = a > 0 && w == l.weight[rows[static_cast<std::size_t>(a - 1)]] ? ly[a - 1] : std::sqrt(w);
      if (ly[a] != ly[0] || ly[a] == 0.0) uniform_ly = false;
    }
    double s = 0.0;
    for (int a = 0; a < m; ++a) s += ly[a] * ly[a] * ydc[a] * ydc[a];
    rep.residual_norm_before = std::sqrt(s);

    // A joint-space level (posture, joint limits, joint trajectory): every active row a has one
    // nonzero, gain g_a on joint j_a, the joints distinct. Then A Z = diag(g) Z(j, :).
    const bool sel = selection(l, m);
    bool sel_uniform = sel;
    for (int a = 1; sel_uniform && a < m; ++a) sel_uniform = sel_gain[a] == sel_gain[0];
    // On every joint with one gain and one weight (A = a I up to the order of the rows): B is b Z
    // with orthonormal columns, b = a ly / lq, so its SVD is known, σ = |b| (r times), and the
    // level is q̇ += Z (b / (b² + λ²)) Zᵀ Ly ẏc exactly.
    if (uniform_lq && uniform_ly && sel_uniform && m == n) {
      const double b = sel_gain[0] * ly[0] / lq[0];
      const double sigma_min = r < std::min(m, n) ? 0.0 : std::abs(b);
      const double lambda = damping(sigma_min, d);
      rep.sigma_min = sigma_min;
      rep.damping = lambda;
      const double g = b / (b * b + lambda * lambda);
      auto yj = yb.head(n);  // ẏc by joint
      for (int a = 0; a < m; ++a) yj[sel_col[static_cast<std::size_t>(a)]] = ydc[a];
      if (z_identity) {
        delta = (g * ly[0]) * yj;
      } else {  // Z (g ly Zᵀ ẏc), as plain loops: r and n are small
        const double c = g * ly[0];
        for (int col = 0; col < r; ++col) {
          const double* zc = Z.col(col).data();
          double v = 0.0;
          for (int j = 0; j < n; ++j) v += zc[j] * yj[j];
          t[col] = c * v;
        }
        delta.setZero();
        for (int col = 0; col < r; ++col) {
          const double* zc = Z.col(col).data();
          const double tc = t[col];
          for (int j = 0; j < n; ++j) delta[j] += zc[j] * tc;
        }
      }
      qdot += delta / lq[0];
      rep.qdot = qdot;
      if (k == last_level) continue;
      // A Z = a Z: every direction of Z is used unless |a| is below the threshold.
      if (std::abs(sel_gain[0]) > options.pinv_threshold) r = 0;
      continue;
    }
    // A joint-space last level with fewer directions left than rows (σ_min = 0 by the rule,
    // λ = d / 2): joints that no higher level moved (a unit column e_j of Z whose row j is zero
    // elsewhere) make B block diagonal: each is a 1 x 1 problem, the other joints and directions
    // a small one.
    if (sel && uniform_lq && uniform_ly && k == last_level && !z_identity &&
        std::min(m, r) < std::min(m, n) &&
        decoupled_last_level(m, ly[0], lq[0], damping(0.0, d), r, qdot)) {
      rep.damping = damping(0.0, d);
      rep.qdot = qdot;
      continue;
    }
    // B = Ly A Z Rᵀ with Lq⁻¹ Z = Q R. Uniform Lq = c I: Q = Z, R = I / c. Z = I: Q = I, R = Lq⁻¹.
    // The first level with one weight per side: B = (ly / lq) A, given to the QR as it is.
    const bool b_is_az = uniform_lq && uniform_ly;
    const bool direct = b_is_az && all_on && z_identity;
    auto Bm = B.topLeftCorner(m, r);
    enum class QKind { Z, Identity, Dense } qkind = QKind::Identity;
    // A Z for the active rows.
    if (direct) {
      // nothing to form
    } else if (all_on && z_identity) {
      AZ.topRows(m) = l.A;
    } else if (sel && !z_identity) {
      for (int a = 0; a < m; ++a)
        AZ.row(a).head(r) = sel_gain[a] * Z.row(sel_col[static_cast<std::size_t>(a)]).head(r);
    } else if (all_on) {
      AZ.topLeftCorner(m, r).noalias() = l.A * Z.leftCols(r);
    } else {
      for (int a = 0; a < m; ++a) {
        const int i = rows[static_cast<std::size_t>(a)];
        if (z_identity)
          AZ.row(a) = l.A.row(i);
        else
          AZ.row(a).head(r).noalias() = l.A.row(i) * Z.leftCols(r);
      }
    }
    if (direct) {
      // qkind Identity
    } else if (uniform_lq) {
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
    for (int a = 0; a < m; ++a) ydc[a] *= ly[a];
    // σ(A Z) = σ(B) lq / ly when B is a multiple of A Z (then it also gives the null space).
    const double scale = b_is_az ? lq[0] / ly[0] : 1.0;
    const double thr = options.pinv_threshold;
    double sigma_min = 0.0, lambda = 0.0;
    bool full_rank = true;
    // The reference SVD is of the m x n matrix: min(m, n) singular values, of which the ones
    // beyond min(m, r) are exactly zero here.
    const int p = std::min(m, r);
    const bool all_sv = p >= std::min(m, n);
    // Unpivoted first: the certified path does not need the ordering; the sweeps do (below).
    if (direct)
      svd.qr(l.A, ly[0] / lq[0], false);
    else
      svd.qr(Bm, 1.0, false);
    double sk = 0.0;
    bool solved = false;
    if (!all_sv && k == last_level) {
      // σ_min = 0 by the rule (fewer directions left than rows): λ = d / 2 whatever R's
      // singular values, and no null space follows; the damped solve needs no σ either.
      lambda = damping(0.0, d);
      solved = svd.factor_solve(ydc.data(), lambda, 0.0, t);
    } else if (svd.certified_sigma_min(thr / scale, sk) && sk * scale > thr) {
      // A full-rank level whose σ_min the factor certifies (the common case away from exact
      // singularities): no sweeps, the damped solve on the factor.
      sigma_min = all_sv ? sk : 0.0;
      lambda = damping(sigma_min, d);
      solved = svd.factor_solve(ydc.data(), lambda, sk, t);
    }
    if (!solved) {
      sigma_min = 0.0;
      full_rank = true;
      if (direct)
        svd.qr(l.A, ly[0] / lq[0]);
      else
        svd.qr(Bm);
      const int sweeps = svd.sweeps(ydc.data());
      if (sweeps < 0) {
        rep.qdot = qdot;
        return {StatusCode::Singular, k, "the SVD of Ly A P Lq⁻¹ did not converge"};
      }
      report.iterations += sweeps;
      if (all_sv) {
        sigma_min = svd.sv[0];
        for (int c = 1; c < p; ++c) sigma_min = std::min(sigma_min, svd.sv[c]);
      }
      lambda = damping(sigma_min, d);
      for (int j = 0; j < p; ++j) full_rank = full_rank && svd.sv[j] * scale > thr;
      // q̇ += Lq⁻¹ Q Vb diag(σ / (σ² + λ²)) Ubᵀ Ly ẏc.
      svd.damped_solve(lambda, t);
    }
    rep.sigma_min = sigma_min;
    rep.damping = lambda;
    switch (qkind) {
      case QKind::Identity: delta = t; break;
      case QKind::Z: delta.noalias() = Z.leftCols(r) * t.head(r); break;
      case QKind::Dense: delta.noalias() = Q.leftCols(r) * t.head(r); break;
    }
    qdot += delta.cwiseQuotient(lq);
    rep.qdot = qdot;

    if (k == last_level) continue;
    // P −= (A P)⁺ (A P): keep the directions of Z whose singular value in A Z is <= threshold.
    int rn = 0, sw = 0;
    if (b_is_az) {
      rn = svd.null_space(full_rank, scale, thr, z_identity, Z, Znew, sw);
    } else {
      sw = svd2.compute(AZ.topLeftCorner(m, r), nullptr);
      if (sw >= 0) {
        report.iterations += sw;
        bool fr = true;
        for (int j = 0; j < svd2.k; ++j) fr = fr && svd2.sv[j] > thr;
        rn = svd2.null_space(fr, 1.0, thr, z_identity, Z, Znew, sw);
      }
    }
    if (sw < 0 || rn < 0) return {StatusCode::Singular, k, "the SVD of A P did not converge"};
    report.iterations += sw;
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
