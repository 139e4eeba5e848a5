// Hierarchical QP velocity solver: a lexicographic cascade of strictly convex QPs.
//
// Level k works in z, q̇ = x + Z z, with Z an orthonormal basis of the null space of the rows the
// levels above fixed (their equality rows and the inequality rows they could not satisfy, at the
// values they reached). Its QP:
//   min ½ Σ_eq w (a q̇ − ẏ)² + ½ Σ_ineq w dist(a q̇, [l, u])² + ½ μ² zᵀ ZᵀWqZ z
//   s.t. the q̇ bounds and the other inequality rows of the levels above (hard constraints; a
//        bound the damping left a row just outside of is relaxed to the value reached).
// So each level keeps what the levels above achieved, and is feasible (x meets all of it).
// The distance term is the slack formulation with the slacks eliminated: an inequality row of
// the level is either free (inside its bounds, a constraint that may block a step) or soft (in
// the objective with its violated bound as target). Primal active set: every iterate is feasible;
// an equality-constrained QP per iteration (Cholesky of the reduced Hessian and of the Schur
// complement of the working set); a blocking constraint enters, a wrong-signed multiplier or a
// soft row back inside its bounds leaves. Warm start: the previous solve's working set and soft
// rows are tried first and kept when they satisfy the KKT conditions; otherwise the loop goes on
// from there (or from z = 0 with what of them still holds) rather than from scratch.
#include <algorithm>
#include <cmath>
#include <limits>

#include "common.hpp"
#include "dense.hpp"
#include "itasc/solver/solver.hpp"

namespace itasc::solver {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

using MatRef = Eigen::Ref<Eigen::MatrixXd>;
using VecRef = Eigen::Ref<Eigen::VectorXd>;

// Dispatch of a kernel templated on its size: kN > 0 fixes the size (1..8, a 7-joint arm's null
// spaces and working sets) so that the short loops unroll; 0 takes it at run time.
// clang-format off
#define ITASC_HQP_DISPATCH(k, fn, ...) \
  switch (k) {                         \
    case 1: return fn<1>(__VA_ARGS__); \
    case 2: return fn<2>(__VA_ARGS__); \
    case 3: return fn<3>(__VA_ARGS__); \
    case 4: return fn<4>(__VA_ARGS__); \
    case 5: return fn<5>(__VA_ARGS__); \
    case 6: return fn<6>(__VA_ARGS__); \
    case 7: return fn<7>(__VA_ARGS__); \
    case 8: return fn<8>(__VA_ARGS__); \
    default: return fn<0>(__VA_ARGS__); \
  }
// clang-format on

// dense::givens_add_row with the rotation written for speed: sqrt(a² + b²) instead of hypot
// (the entries are far from overflow: L's diagonal is >= damping·sqrt(w_q), rows are task
// Jacobians), and the plane rotation on unaliased columns so that it vectorises.
template <int kN>
void givens_raw(double* L, Eigen::Index ld, Eigen::Index k_rt, double* c, double* __restrict dd,
                double t) noexcept {
  const Eigen::Index k = kN > 0 ? kN : k_rt;
  for (Eigen::Index j = 0; j < k; ++j) {
    const double b = dd[j];
    if (b == 0.0) continue;
    double* __restrict lj = L + j * ld;
    const double a = lj[j];
    const double rho = std::sqrt(a * a + b * b);
    const double inv = 1.0 / rho;
    const double cs = a * inv, sn = b * inv;
    lj[j] = rho;
#pragma GCC unroll 8
    for (Eigen::Index i = j + 1; i < k; ++i) {
      const double x = lj[i], y = dd[i];
      lj[i] = cs * x + sn * y;
      dd[i] = cs * y - sn * x;
    }
    const double x = c[j];
    c[j] = cs * x + sn * t;
    t = cs * t - sn * x;
  }
}
void givens_add_row(MatRef L, VecRef c, VecRef d, double t) noexcept {
  const Eigen::Index k = L.rows(), ld = L.outerStride();
  double* const lp = L.data();
  double* const cp = c.data();
  double* const dp = d.data();
  ITASC_HQP_DISPATCH(k, givens_raw, lp, ld, k, cp, dp, t)
}

// L (r x r lower, L Lᵀ the Hessian so far) and c (r) absorb the rows b_a of B (mb x r, leading
// dimension ldb) with targets t_a at once: Householder QR of [Lᵀ; B] with right-hand side
// [c; t]. Lᵀ is upper triangular, so column j's reflector mixes row j with B's rows only. The
// same orthogonal update as Givens rotations row by row, with one square root and two
// independent divisions per column instead of per row and column (their latency dominated the
// level setup). L keeps a positive diagonal; B and t are destroyed.
void householder_add_rows(double* L, Eigen::Index ldl, int r, double* B, Eigen::Index ldb, int mb,
                          double* c, double* __restrict t) noexcept {
  for (int j = 0; j < r; ++j) {
    double* __restrict bj = B + j * ldb;
    double sigma = 0.0;
    for (int a = 0; a < mb; ++a) sigma += bj[a] * bj[a];
    if (sigma == 0.0) continue;
    double* __restrict lj = L + j * ldl;  // lj[i] = L(i, j) = row j, column i of Lᵀ
    const double x0 = lj[j];
    const double beta = std::sqrt(x0 * x0 + sigma);
    const double v0 = x0 > 0.0 ? -sigma / (x0 + beta) : x0 - beta;  // x0 − beta, no cancellation
    const double iv = 1.0 / v0;
    const double tau = -v0 / beta;
    for (int a = 0; a < mb; ++a) bj[a] *= iv;  // the reflector u = [1; b_j / v0]
    lj[j] = beta;
    for (int i = j + 1; i < r; ++i) {
      double* __restrict bi = B + i * ldb;
      double s = lj[i];
      for (int a = 0; a < mb; ++a) s += bj[a] * bi[a];
      s *= tau;
      lj[i] -= s;
      for (int a = 0; a < mb; ++a) bi[a] -= s * bj[a];
    }
    double s = c[j];
    for (int a = 0; a < mb; ++a) s += bj[a] * t[a];
    s *= tau;
    c[j] -= s;
    for (int a = 0; a < mb; ++a) t[a] -= s * bj[a];
  }
}

// x <- L⁻¹ x and x <- L⁻ᵀ x for the lower-triangular factor L, by columns (contiguous memory;
// dense::solve_lower walks L by rows), on raw column-major storage (leading dimension ld): in the
// hot loop of the active set an Eigen::Ref per call costs more than the arithmetic of these
// sizes. lsolve starts at x's first nonzero: a working bound's row in Z = I is a unit vector.
template <int kN>
void lsolve_raw(const double* __restrict L, Eigen::Index ld, Eigen::Index k_rt,
                const double* __restrict inv, double* __restrict x) noexcept {
  const Eigen::Index k = kN > 0 ? kN : k_rt;
  Eigen::Index j = 0;
  while (j < k && x[j] == 0.0) ++j;
  for (; j < k; ++j) {
    const double* __restrict lj = L + j * ld;
    const double xj = x[j] *= inv[j];
#pragma GCC unroll 8
    for (Eigen::Index i = j + 1; i < k; ++i) x[i] -= xj * lj[i];
  }
}
template <int kN>
void ltsolve_raw(const double* __restrict L, Eigen::Index ld, Eigen::Index k_rt,
                 const double* __restrict inv, double* __restrict x) noexcept {
  const Eigen::Index k = kN > 0 ? kN : k_rt;
  for (Eigen::Index i = k - 1; i >= 0; --i) {
    const double* __restrict li = L + i * ld;
    double s = x[i];
#pragma GCC unroll 8
    for (Eigen::Index p = i + 1; p < k; ++p) s -= li[p] * x[p];
    x[i] = s * inv[i];
  }
}
template <int kN>
double dotp_raw(const double* __restrict a, const double* __restrict b, int k_rt) noexcept {
  const int k = kN > 0 ? kN : k_rt;
  double s = 0.0;
#pragma GCC unroll 8
  for (int i = 0; i < k; ++i) s += a[i] * b[i];
  return s;
}
// inv: the reciprocals of L's diagonal (computed once per factor: the divisions, independent
// there, would otherwise sit on the substitution's dependency chain).
inline void lsolve(const double* L, Eigen::Index ld, Eigen::Index k, const double* inv,
                   double* x) noexcept {
  ITASC_HQP_DISPATCH(k, lsolve_raw, L, ld, k, inv, x)
}
inline void ltsolve(const double* L, Eigen::Index ld, Eigen::Index k, const double* inv,
                    double* x) noexcept {
  ITASC_HQP_DISPATCH(k, ltsolve_raw, L, ld, k, inv, x)
}
inline void diag_inverse(const double* L, Eigen::Index ld, Eigen::Index k, double* inv) noexcept {
  for (Eigen::Index j = 0; j < k; ++j) inv[j] = 1.0 / L[j * ld + j];
}
inline double dotp(const double* a, const double* b, int k) noexcept {
  ITASC_HQP_DISPATCH(k, dotp_raw, a, b, k)
}
#undef ITASC_HQP_DISPATCH

// The null-space update of a level: Householder QR with column pivoting of T (r x c, T = the
// level's fixed rows in Z coordinates, transposed) up to its rank (diagonal of R above
// `threshold`); then Z's first r - rank columns <- Z Q[:, rank:r], an orthonormal basis of
// Z·null(Tᵀ). Only those columns of Q are formed (from e_j by the reflectors), rather than
// applying every reflector to all of Z: the columns Q[:, :rank] are dropped anyway. Z = I
// (z_identity, n == r) takes Q's columns as they are. tau: r entries; Qs (r x r) and Ws
// (n x r): scratch. Returns the rank.
int nullspace_update(MatRef T, MatRef Z, bool z_identity, double threshold, VecRef tau, MatRef Qs,
                     MatRef Ws) noexcept {
  const Eigen::Index r = T.rows(), c = T.cols(), n = Z.rows();
  const Eigen::Index ldt = T.outerStride();
  double* const tp = T.data();
  double* __restrict tv = tau.data();
  const Eigen::Index steps = std::min(r, c);
  int rank = 0;
  for (Eigen::Index k = 0; k < steps; ++k) {
    const Eigen::Index m = r - k;
    Eigen::Index best = k;
    double best_n = -1.0;
    for (Eigen::Index j = k; j < c; ++j) {
      const double* __restrict tj = tp + j * ldt + k;
      double nj = 0.0;
      for (Eigen::Index i = 0; i < m; ++i) nj += tj[i] * tj[i];
      if (nj > best_n) best_n = nj, best = j;
    }
    const double alpha = std::sqrt(best_n);
    if (alpha <= threshold) break;
    if (best != k) {
      double* __restrict a = tp + k * ldt;
      double* __restrict b = tp + best * ldt;
      for (Eigen::Index i = 0; i < r; ++i) std::swap(a[i], b[i]);
    }
    double* __restrict x = tp + k * ldt + k;  // v = [1, x[1..m-1]]
    const double beta = x[0] >= 0.0 ? -alpha : alpha;
    const double v0 = x[0] - beta;
    const double iv = 1.0 / v0;
    for (Eigen::Index i = 1; i < m; ++i) x[i] *= iv;
    tv[k] = -v0 / beta;
    x[0] = beta;
    for (Eigen::Index j = k + 1; j < c; ++j) {
      double* __restrict y = tp + j * ldt + k;
      double s = y[0];
      for (Eigen::Index i = 1; i < m; ++i) s += x[i] * y[i];
      s *= tv[k];
      y[0] -= s;
      for (Eigen::Index i = 1; i < m; ++i) y[i] -= s * x[i];
    }
    ++rank;
  }
  if (rank == 0) return 0;
  const Eigen::Index keep = r - rank;
  // Q[:, rank + jj] = H_0 H_1 ... H_{rank-1} e_{rank + jj}.
  const Eigen::Index ldq = z_identity ? Z.outerStride() : Qs.outerStride();
  double* const qp = z_identity ? Z.data() : Qs.data();
  for (Eigen::Index jj = 0; jj < keep; ++jj) {
    double* __restrict q = qp + jj * ldq;
    for (Eigen::Index i = 0; i < r; ++i) q[i] = 0.0;
    q[rank + jj] = 1.0;
    for (Eigen::Index k = rank - 1; k >= 0; --k) {
      const double* __restrict v = tp + k * ldt + k;
      const Eigen::Index m = r - k;
      double s = q[k];
      for (Eigen::Index i = 1; i < m; ++i) s += v[i] * q[k + i];
      s *= tv[k];
      q[k] -= s;
      for (Eigen::Index i = 1; i < m; ++i) q[k + i] -= s * v[i];
    }
  }
  if (z_identity) return rank;
  // Ws = Z Q[:, rank:], then into Z's first columns.
  const Eigen::Index ldz = Z.outerStride(), ldw = Ws.outerStride();
  const double* const zp = Z.data();
  double* const wp = Ws.data();
  for (Eigen::Index jj = 0; jj < keep; ++jj) {
    double* __restrict w = wp + jj * ldw;
    const double* __restrict q = qp + jj * ldq;
    for (Eigen::Index i = 0; i < n; ++i) w[i] = 0.0;
    for (Eigen::Index p = 0; p < r; ++p) {
      const double* __restrict zc = zp + p * ldz;
      const double qv = q[p];
      for (Eigen::Index i = 0; i < n; ++i) w[i] += qv * zc[i];
    }
  }
  Z.leftCols(keep) = Ws.leftCols(keep);
  return rank;
}

}  // namespace

struct HqpSolver::Impl {
  ProblemLayout layout;
  HqpOptions options;
  Report report;
  int n, levels, total;
  std::vector<int> level_offset;  // global row index of each level's first row

  // Null-space basis and current point.
  Eigen::MatrixXd Z;
  Eigen::VectorXd x;

  // Hard constraints: rows G (n + total), bounds, ids (joint j: j; row g: n + g). Gt: their
  // normals in Z coordinates, one column each (contiguous for the dot products of the loop).
  Eigen::MatrixXd G, Gt;
  Eigen::VectorXd glo, ghi, gv;
  std::vector<int> gid;
  std::vector<int> unit;  // per hard position: j if its normal in Z coordinates is e_j, else -1
  std::vector<int> pos_of_id;
  int nh = 0;

  // Level rows, reduced: equality (weighted) and inequality (unweighted).
  Eigen::MatrixXd De, Cz, F, Tq;
  Eigen::VectorXd ax, te, cv, cl, cu, cw;
  std::vector<int> eq_row, in_row;
  std::vector<signed char> soft;  // per inequality row of the level: 0 free, +1 upper, -1 lower

  // Active-set workspace.
  Eigen::MatrixXd H0, H, Y, S;
  Eigen::VectorXd g0, g, z, zs, zu, p, lam, tmp, tmpk;
  std::vector<int> ws;             // working set: positions into the hard list
  std::vector<signed char> wside;  // per hard position: 0 not in working set, ±1 side
  std::vector<std::uint8_t> hdep;  // per hard position: in the span of the working set
  std::vector<int> perm;           // row permutation of the pinned solve
  Eigen::VectorXd zu0;             // the level's unconstrained minimiser without soft rows
  Eigen::MatrixXd Yc, Wc;  // per hard position: L⁻¹ g and H⁻¹ g with the base factor (no soft rows)
  std::vector<std::uint8_t> yc_valid;
  std::vector<const double*> ycol;  // per working-set slot: its column of L⁻¹ Gwᵀ
  bool zu0_valid = false;
  const double* Lf = nullptr;  // the factor of the last EQP: H0 (no soft rows) or H
  const double* Ld = nullptr;  // the reciprocals of its diagonal: dinv0 or dinv
  Eigen::VectorXd dinv0, dinv, sinv;

  // Warm start per level.
  std::vector<std::vector<int>> warm_ids;
  std::vector<std::vector<signed char>> warm_sides;
  std::vector<int> warm_count;
  std::vector<std::vector<signed char>> warm_soft;
  std::vector<std::uint8_t> warm_valid;

  Impl(const ProblemLayout& l, HqpOptions o)
      : layout(l), options(o), n(l.joints()), levels(l.levels()), total(l.total_rows()) {
    level_offset.resize(static_cast<std::size_t>(levels));
    int off = 0;
    for (int k = 0; k < levels; ++k)
      level_offset[static_cast<std::size_t>(k)] = off, off += l.rows(k);
    const int mh = n + total;
    const int m = std::max(1, l.max_rows());
    Z.resize(n, n);
    x.resize(n);
    G.resize(mh, n);
    Gt.resize(n, mh);
    glo.resize(mh);
    ghi.resize(mh);
    gv.resize(mh);
    gid.resize(static_cast<std::size_t>(mh));
    unit.assign(static_cast<std::size_t>(mh), -1);
    pos_of_id.assign(static_cast<std::size_t>(mh), -1);
    De.resize(m, n);
    ax.resize(m);
    Cz.resize(m, n);
    F.resize(m, n);
    Tq.resize(n, m);
    te.resize(m);
    cv.resize(m);
    cl.resize(m);
    cu.resize(m);
    cw.resize(m);
    eq_row.resize(static_cast<std::size_t>(m));
    in_row.resize(static_cast<std::size_t>(m));
    soft.resize(static_cast<std::size_t>(m));
    H0.resize(n, n);
    H.resize(n, n);
    Y.resize(n, n);
    S.resize(n, n);
    g0.resize(n);
    g.resize(n);
    z.resize(n);
    zs.resize(n);
    zu.resize(n);
    zu0.resize(n);
    dinv0.resize(n);
    dinv.resize(n);
    sinv.resize(n);
    Yc.resize(n, mh);
    Wc.resize(n, mh);
    yc_valid.assign(static_cast<std::size_t>(mh), 0);
    ycol.assign(static_cast<std::size_t>(n), nullptr);
    p.resize(n);
    lam.resize(n);
    tmp.resize(n);
    tmpk.resize(n);
    ws.resize(static_cast<std::size_t>(n));
    wside.assign(static_cast<std::size_t>(mh), 0);
    hdep.assign(static_cast<std::size_t>(mh), 0);
    perm.assign(static_cast<std::size_t>(n), 0);
    warm_ids.assign(static_cast<std::size_t>(levels),
                    std::vector<int>(static_cast<std::size_t>(n)));
    warm_sides.assign(static_cast<std::size_t>(levels),
                      std::vector<signed char>(static_cast<std::size_t>(n)));
    warm_count.assign(static_cast<std::size_t>(levels), 0);
    warm_soft.resize(static_cast<std::size_t>(levels));
    for (int k = 0; k < levels; ++k)
      warm_soft[static_cast<std::size_t>(k)].assign(static_cast<std::size_t>(l.rows(k)), 0);
    warm_valid.assign(static_cast<std::size_t>(levels), 0);
    detail::size_report(l, report);
  }

  Status solve(const Problem& problem, Eigen::Ref<Eigen::VectorXd> qdot) noexcept;

 private:
  enum class Eqp { Ok, Singular };
  Eqp solve_eqp(int r, int nw, int ni) noexcept;
  void hinv_gw(int r, int nw, bool any_soft, const double* v, double* __restrict out) noexcept;
  bool kkt_holds(int r, int nw, int ni) noexcept;
  bool depends_on_working_set(int h, int r) noexcept;
  bool solve_pinned(int r) noexcept;
  bool hard_feasible(int r, const Eigen::VectorXd& at) const noexcept;
  void classify_rows(int r, int ni, const Eigen::VectorXd& at) noexcept;
  int solve_level(int k, int r, int ni, Status& status) noexcept;
  // Gt.col(h)ᵀ v; a q̇ bound while Z = I has the unit normal e_j (unit[h] = j): v[j], exactly.
  double gdot(int h, const double* v, int r) const noexcept {
    const int u = unit[static_cast<std::size_t>(h)];
    return u >= 0 ? v[u] : dotp(Gt.col(h).data(), v, r);
  }
  double hard_value(int h, int r, const Eigen::VectorXd& at) const noexcept {
    return gv[h] + gdot(h, at.data(), r);
  }
  double ineq_value(int i, int r, const Eigen::VectorXd& at) const noexcept {
    return cv[i] + Cz.row(i).head(r).dot(at.head(r));
  }
  int ws_count = 0;
  int max_it = 0;
};

// Equality-constrained QP with the current working set and soft rows:
//   min ½ zᵀ H z + gᵀ z  s.t. Gt_wᵀ z = bound − gv (w in working set).
// zs, lam (per working-set slot) out.
HqpSolver::Impl::Eqp HqpSolver::Impl::solve_eqp(int r, int nw, int ni) noexcept {
  // Factor of the level's Hessian from the base (regularisation and equality rows) plus the soft
  // rows, by Givens rotations: H = L Lᵀ, zu = L⁻ᵀ c the unconstrained minimiser. Without soft
  // rows it is the base factor itself, and its zu is the same for every iteration of the level.
  bool any_soft = false;
  for (int i = 0; i < ni && !any_soft; ++i) any_soft = soft[static_cast<std::size_t>(i)] != 0;
  const Eigen::Index ld = H.outerStride();
  if (!any_soft) {
    Lf = H0.data();
    Ld = dinv0.data();
    if (!zu0_valid) {
      zu0.head(r) = g0.head(r);
      diag_inverse(Lf, ld, r, dinv0.data());
      ltsolve(Lf, ld, r, dinv0.data(), zu0.data());
      zu0_valid = true;
    }
    zu.head(r) = zu0.head(r);
  } else {
    auto Hm = H.topLeftCorner(r, r);
    for (int c = 0; c < r; ++c) Hm.col(c).tail(r - c) = H0.col(c).segment(c, r - c);
    zu.head(r) = g0.head(r);
    for (int i = 0; i < ni; ++i) {
      const signed char s = soft[static_cast<std::size_t>(i)];
      if (s == 0) continue;
      const double sw = std::sqrt(cw[i]);
      const double target = s > 0 ? cu[i] : cl[i];
      tmpk.head(r) = sw * Cz.row(i).head(r).transpose();
      givens_add_row(Hm, zu.head(r), tmpk.head(r), sw * (target - cv[i]));
    }
    Lf = H.data();
    Ld = dinv.data();
    diag_inverse(Lf, ld, r, dinv.data());
    ltsolve(Lf, ld, r, dinv.data(), zu.data());
  }
  if (nw == 0) {
    zs.head(r) = zu.head(r);
    return Eqp::Ok;
  }
  if (nw == r) return solve_pinned(r) ? Eqp::Ok : Eqp::Singular;
  // Y = L⁻¹ Gwᵀ (r x nw), S = Yᵀ Y, λ = S⁻¹ (Gw zu − h), zs = zu − H⁻¹ Gwᵀ λ.
  const Eigen::Index ldy = Y.outerStride(), lds = S.outerStride();
  double* const yp = Y.data();
  double* const sp = S.data();
  double* __restrict lm = lam.data();
  double* __restrict tv = tmp.data();
  double* __restrict tk = tmpk.data();
  const double* __restrict zup = zu.data();
  // Without soft rows L is the level's base factor: a hard row's L⁻¹ g is kept for the level's
  // later iterations (a constraint leaves and enters the working set again, or stays).
  for (int a = 0; a < nw; ++a) {
    const int h = ws[static_cast<std::size_t>(a)];
    const auto hu = static_cast<std::size_t>(h);
    double* ya = any_soft ? yp + a * ldy : Yc.col(h).data();
    if (any_soft || !yc_valid[hu]) {
      const double* __restrict gh = Gt.col(h).data();
      for (int j = 0; j < r; ++j) ya[j] = gh[j];
      lsolve(Lf, ld, r, Ld, ya);
      if (!any_soft) {
        double* __restrict wh = Wc.col(h).data();
        for (int j = 0; j < r; ++j) wh[j] = ya[j];
        ltsolve(Lf, ld, r, Ld, wh);
        yc_valid[hu] = 1;
      }
    }
    ycol[static_cast<std::size_t>(a)] = ya;
    const double bound = wside[static_cast<std::size_t>(h)] > 0 ? ghi[h] : glo[h];
    lm[a] = gdot(h, zup, r) - (bound - gv[h]);
  }
  for (int a = 0; a < nw; ++a)
    for (int b = a; b < nw; ++b)
      sp[a * lds + b] =
          dotp(ycol[static_cast<std::size_t>(a)], ycol[static_cast<std::size_t>(b)], r);
  auto Sm = S.topLeftCorner(nw, nw);
  if (!dense::cholesky(Sm)) return Eqp::Singular;
  diag_inverse(sp, lds, nw, sinv.data());
  lsolve(sp, lds, nw, sinv.data(), lm);
  ltsolve(sp, lds, nw, sinv.data(), lm);
  hinv_gw(r, nw, any_soft, lm, tv);
  double* __restrict zsp = zs.data();
  for (int j = 0; j < r; ++j) zsp[j] = zup[j] - tv[j];
  // One step of iterative refinement on the working constraints: the damping makes H
  // ill-conditioned (cond ~ |A|² / damping²) and the range-space solve meets them only to
  // ~cond·eps; a working row a few 1e-9 off its bound would break the hard bounds' promise.
  // Skipped when they already hold to 1e-13.
  bool accurate = true;
  for (int a = 0; a < nw; ++a) {
    const int h = ws[static_cast<std::size_t>(a)];
    const double rhs = (wside[static_cast<std::size_t>(h)] > 0 ? ghi[h] : glo[h]) - gv[h];
    tk[a] = gdot(h, zsp, r) - rhs;
    accurate = accurate && std::abs(tk[a]) <= 1e-13 * (1.0 + std::abs(rhs));
  }
  if (accurate) return Eqp::Ok;
  lsolve(sp, lds, nw, sinv.data(), tk);
  ltsolve(sp, lds, nw, sinv.data(), tk);
  for (int a = 0; a < nw; ++a) lm[a] += tk[a];
  hinv_gw(r, nw, any_soft, tk, tv);
  for (int j = 0; j < r; ++j) zsp[j] -= tv[j];
  return Eqp::Ok;
}

// out = H⁻¹ Gwᵀ v = L⁻ᵀ Y v; without soft rows from the kept columns H⁻¹ g of the working set.
void HqpSolver::Impl::hinv_gw(int r, int nw, bool any_soft, const double* v,
                              double* __restrict out) noexcept {
  for (int j = 0; j < r; ++j) out[j] = 0.0;
  for (int a = 0; a < nw; ++a) {
    const double* __restrict ya = any_soft ? ycol[static_cast<std::size_t>(a)]
                                           : Wc.col(ws[static_cast<std::size_t>(a)]).data();
    const double va = v[a];
    for (int j = 0; j < r; ++j) out[j] += ya[j] * va;
  }
  if (any_soft) ltsolve(Lf, H.outerStride(), r, Ld, out);
}

// The working set pins z (r constraints in r dimensions): z solves Gw z = h directly and
// λ solves Gwᵀ λ = −H (z − zu), by LU with partial pivoting of Gw in S. The range-space formulas
// would go through S = Gw H⁻¹ Gwᵀ, whose condition is cond(Gw)² cond(H): a lower level pinned by
// bounds that a higher level pressed against (their normals nearly dependent in the null space
// it leaves, to ~damping²) then meets them only to ~1e-6.
bool HqpSolver::Impl::solve_pinned(int r) noexcept {
  auto M = S.topLeftCorner(r, r);
  for (int a = 0; a < r; ++a) {
    const int h = ws[static_cast<std::size_t>(a)];
    M.row(a) = Gt.col(h).head(r).transpose();
    zs[a] = (wside[static_cast<std::size_t>(h)] > 0 ? ghi[h] : glo[h]) - gv[h];
  }
  // P M = L U, L unit lower, U upper, both in M; perm[a] = the row of M now at a.
  for (int a = 0; a < r; ++a) perm[static_cast<std::size_t>(a)] = a;
  for (int c = 0; c < r; ++c) {
    Eigen::Index piv;
    const double big = M.col(c).tail(r - c).cwiseAbs().maxCoeff(&piv);
    if (!(big > 0.0)) return false;
    piv += c;
    if (piv != c) {
      M.row(c).swap(M.row(piv));
      std::swap(perm[static_cast<std::size_t>(c)], perm[static_cast<std::size_t>(piv)]);
    }
    for (int i = c + 1; i < r; ++i) {
      const double f = M(i, c) /= M(c, c);
      if (f != 0.0) M.row(i).tail(r - c - 1) -= f * M.row(c).tail(r - c - 1);
    }
  }
  // z: L U z = P h.
  for (int a = 0; a < r; ++a) tmp[a] = zs[perm[static_cast<std::size_t>(a)]];
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < i; ++j) tmp[i] -= M(i, j) * tmp[j];
  for (int i = r - 1; i >= 0; --i) {
    for (int j = i + 1; j < r; ++j) tmp[i] -= M(i, j) * tmp[j];
    tmp[i] /= M(i, i);
  }
  zs.head(r) = tmp.head(r);
  // −H (z − zu) = −L Lᵀ (z − zu), with the factor of solve_eqp (Lf).
  const Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>> Hm(Lf, r, r,
                                                                      Eigen::OuterStride<>(n));
  tmpk.head(r) = zs.head(r) - zu.head(r);
  for (int i = 0; i < r; ++i) tmp[i] = Hm.col(i).tail(r - i).dot(tmpk.segment(i, r - i));
  for (int i = r - 1; i >= 0; --i) {
    double v = 0.0;
    for (int j = 0; j <= i; ++j) v += Hm(i, j) * tmp[j];
    tmpk[i] = -v;
  }
  // λ: Mᵀ λ = Uᵀ Lᵀ P λ = tmpk.
  for (int i = 0; i < r; ++i) {
    for (int j = 0; j < i; ++j) tmpk[i] -= M(j, i) * tmpk[j];
    tmpk[i] /= M(i, i);
  }
  for (int i = r - 1; i >= 0; --i)
    for (int j = i + 1; j < r; ++j) tmpk[i] -= M(j, i) * tmpk[j];
  for (int a = 0; a < r; ++a) lam[perm[static_cast<std::size_t>(a)]] = tmpk[a];
  return true;
}

// Whether hard row h (in Z coordinates) lies in the span of the working set's rows, relative to
// rank_threshold. Modified Gram-Schmidt, twice, in the scratch Y (free between EQP solves).
bool HqpSolver::Impl::depends_on_working_set(int h, int r) noexcept {
  // Unit normals (q̇ bounds while Z = I) are orthonormal: dependent only on the same one.
  if (const int u = unit[static_cast<std::size_t>(h)]; u >= 0) {
    bool all_unit = true, same = false;
    for (int a = 0; a < ws_count; ++a) {
      const int ua = unit[static_cast<std::size_t>(ws[static_cast<std::size_t>(a)])];
      all_unit = all_unit && ua >= 0;
      same = same || ua == u;
    }
    if (all_unit) return same;
  }
  auto Q = Y.topLeftCorner(r, ws_count + 1);
  int q = 0;
  for (int a = 0; a <= ws_count; ++a) {
    const int row = a < ws_count ? ws[static_cast<std::size_t>(a)] : h;
    Q.col(q) = Gt.col(row).head(r);
    const double n0 = Q.col(q).norm();
    for (int pass = 0; pass < 2; ++pass)
      for (int b = 0; b < q; ++b) Q.col(q) -= Q.col(b).dot(Q.col(q)) * Q.col(b);
    const double n1 = Q.col(q).norm();
    if (a == ws_count) return n1 <= options.rank_threshold * n0;
    if (n1 > 0.0) Q.col(q++) /= n1;
  }
  return false;
}

// Whether every hard constraint holds at `at` (to the tolerance of an active bound).
bool HqpSolver::Impl::hard_feasible(int r, const Eigen::VectorXd& at) const noexcept {
  for (int h = 0; h < nh; ++h) {
    const double v = hard_value(h, r, at);
    if (v < glo[h] - detail::at_tol(glo[h]) || v > ghi[h] + detail::at_tol(ghi[h])) return false;
  }
  return true;
}

// Soft or free, as the level's inequality rows are at `at`: outside a bound, its distance is in
// the objective.
void HqpSolver::Impl::classify_rows(int r, int ni, const Eigen::VectorXd& at) noexcept {
  for (int i = 0; i < ni; ++i) {
    const double v = ineq_value(i, r, at);
    soft[static_cast<std::size_t>(i)] =
        v > cu[i] + detail::at_tol(cu[i]) ? 1 : (v < cl[i] - detail::at_tol(cl[i]) ? -1 : 0);
  }
}

// Whether zs (with lam) satisfies the level's KKT conditions: used to accept a warm start.
bool HqpSolver::Impl::kkt_holds(int r, int nw, int ni) noexcept {
  const double tol = options.tolerance;
  for (int h = 0; h < nh; ++h) {
    if (wside[static_cast<std::size_t>(h)] != 0) continue;
    const double v = hard_value(h, r, zs);
    if (v < glo[h] - detail::at_tol(glo[h]) || v > ghi[h] + detail::at_tol(ghi[h])) return false;
  }
  for (int i = 0; i < ni; ++i) {
    const double v = ineq_value(i, r, zs);
    const signed char s = soft[static_cast<std::size_t>(i)];
    if (s == 0 && (v < cl[i] - detail::at_tol(cl[i]) || v > cu[i] + detail::at_tol(cu[i])))
      return false;
    if (s > 0 && v < cu[i] - detail::at_tol(cu[i])) return false;
    if (s < 0 && v > cl[i] + detail::at_tol(cl[i])) return false;
  }
  for (int a = 0; a < nw; ++a) {
    const int h = ws[static_cast<std::size_t>(a)];
    if (wside[static_cast<std::size_t>(h)] * lam[a] < -tol) return false;
  }
  return true;
}

// The active-set loop of level k (r > 0 free dimensions, ni inequality rows of the level).
// Leaves z (the step in Z coordinates) and the final working set; returns the iteration count.
int HqpSolver::Impl::solve_level(int k, int r, int ni, Status& status) noexcept {
  const double tol = options.tolerance;
  const auto ku = static_cast<std::size_t>(k);
  int it = 0;
  bool resume = false;
  // Warm start: the previous working set (constraints that still exist) and soft rows.
  if (options.warm_start && warm_valid[ku]) {
    ws_count = 0;
    for (int a = 0; a < warm_count[ku] && ws_count < r; ++a) {
      const int h = pos_of_id[static_cast<std::size_t>(warm_ids[ku][static_cast<std::size_t>(a)])];
      if (h < 0 || wside[static_cast<std::size_t>(h)] != 0) continue;
      const signed char side = warm_sides[ku][static_cast<std::size_t>(a)];
      if ((side > 0 && !std::isfinite(ghi[h])) || (side < 0 && !std::isfinite(glo[h]))) continue;
      wside[static_cast<std::size_t>(h)] = side;
      ws[static_cast<std::size_t>(ws_count++)] = h;
    }
    for (int i = 0; i < ni; ++i) {
      signed char s = warm_soft[ku][static_cast<std::size_t>(in_row[static_cast<std::size_t>(i)])];
      if ((s > 0 && !std::isfinite(cu[i])) || (s < 0 && !std::isfinite(cl[i]))) s = 0;
      soft[static_cast<std::size_t>(i)] = s;
    }
    ++it;
    std::fill(hdep.begin(), hdep.begin() + nh, 0);
    bool eqp_ok = solve_eqp(r, ws_count, ni) == Eqp::Ok;
    if (eqp_ok && kkt_holds(r, ws_count, ni)) {
      z.head(r) = zs.head(r);
      return it;
    }
    // The problem moved since the last cycle: a constraint the warm solution violates has usually
    // just become active. The most violated one joins the working set (unless it depends on it)
    // and the equality-constrained QP is solved again. (Once: more rounds do not pay when the
    // problem jumped.)
    if (eqp_ok && ws_count < r) {
      int worst = -1;
      double worst_v = 0.0;
      signed char worst_side = 0;
      for (int h = 0; h < nh; ++h) {
        if (wside[static_cast<std::size_t>(h)] != 0) continue;
        const double v = hard_value(h, r, zs);
        const double below = glo[h] - detail::at_tol(glo[h]) - v,
                     above = v - ghi[h] - detail::at_tol(ghi[h]);
        if (below > worst_v) worst_v = below, worst = h, worst_side = -1;
        if (above > worst_v) worst_v = above, worst = h, worst_side = 1;
      }
      if (worst >= 0 && !depends_on_working_set(worst, r)) {
        wside[static_cast<std::size_t>(worst)] = worst_side;
        ws[static_cast<std::size_t>(ws_count++)] = worst;
        ++it;
        eqp_ok = solve_eqp(r, ws_count, ni) == Eqp::Ok;
      }
    }
    if (eqp_ok) {
      z.head(r) = zs.head(r);
      if (kkt_holds(r, ws_count, ni)) return it;
      // Not optimal, but if the hard constraints hold there it is a valid primal iterate (its
      // working constraints are at their bounds): the active-set loop resumes from it instead of
      // starting over from z = 0.
      resume = hard_feasible(r, z);
    }
    if (!eqp_ok) {
      for (int a = 0; a < ws_count; ++a)
        wside[static_cast<std::size_t>(ws[static_cast<std::size_t>(a)])] = 0;
    } else if (!resume) {
      // Otherwise from z = 0 (feasible), keeping the working constraints that are active there and
      // the soft rows: the walk from z = 0 then mostly re-enters what the last cycle had.
      z.head(r).setZero();
      int kept = 0;
      for (int a = 0; a < ws_count; ++a) {
        const int h = ws[static_cast<std::size_t>(a)];
        const double bound = wside[static_cast<std::size_t>(h)] > 0 ? ghi[h] : glo[h];
        if (std::abs(gv[h] - bound) <= detail::at_tol(bound))
          ws[static_cast<std::size_t>(kept++)] = h;
        else
          wside[static_cast<std::size_t>(h)] = 0;
      }
      ws_count = kept;
      // A soft row inside its bounds stays soft (like a working constraint with a wrong-signed
      // multiplier, it leaves at the next minimiser if it must): the first step then heads for
      // the last cycle's optimum.
      for (int i = 0; i < ni; ++i) {
        const double v = cv[i];
        signed char& sf = soft[static_cast<std::size_t>(i)];
        if (v > cu[i] + detail::at_tol(cu[i]))
          sf = 1;
        else if (v < cl[i] - detail::at_tol(cl[i]))
          sf = -1;
      }
      resume = true;
    } else {
      classify_rows(r, ni, z);
    }
  }
  if (!resume) {
    // Cold start at z = 0 (feasible: x satisfies every hard constraint).
    ws_count = 0;
    std::fill(hdep.begin(), hdep.begin() + nh, 0);
    z.head(r).setZero();
    classify_rows(r, ni, z);
  }
  while (it < max_it) {
    ++it;
    if (solve_eqp(r, ws_count, ni) != Eqp::Ok) {
      status = {StatusCode::Singular, k,
                "the reduced Hessian or the working set became singular (increase damping)"};
      return it;
    }
    p.head(r) = zs.head(r) - z.head(r);
    const double pn = p.head(r).lpNorm<Eigen::Infinity>();
    // With r working constraints z is pinned: any step is rounding.
    if (ws_count < r && pn > 1e-13 * (1.0 + z.head(r).lpNorm<Eigen::Infinity>())) {
      // Ratio test over the hard constraints outside the working set and the free rows.
      double alpha = 1.0;
      int block = -1;
      bool block_hard = false;
      signed char block_side = 0;
      double block_s = 0.0;
      for (;;) {
        alpha = 1.0, block = -1, block_hard = false, block_side = 0;
        for (int h = 0; h < nh; ++h) {
          if (wside[static_cast<std::size_t>(h)] != 0 || hdep[static_cast<std::size_t>(h)])
            continue;
          const double s = gdot(h, p.data(), r);
          if (std::abs(s) <= 1e-14 * pn) continue;
          const double v = hard_value(h, r, z);
          const double a = s > 0 ? (ghi[h] - v) / s : (glo[h] - v) / s;
          if (a < alpha)
            alpha = a, block = h, block_hard = true, block_side = s > 0 ? 1 : -1, block_s = s;
        }
        // A hard row in the span of the working set keeps its value along p in exact arithmetic;
        // it only seems to block by the rounding of the step (~cond(H) eps, the damping makes H
        // ill-conditioned). Such a row (e.g. a task row repeating a q̇ bound, both at the bound)
        // must not enter: the working set would turn singular and cycle.
        if (block_hard && ws_count > 0 &&
            std::abs(block_s) <= 1e-6 * Gt.col(block).head(r).norm() * p.head(r).norm() &&
            depends_on_working_set(block, r)) {
          hdep[static_cast<std::size_t>(block)] = 1;
          continue;
        }
        break;
      }
      for (int i = 0; i < ni; ++i) {
        if (soft[static_cast<std::size_t>(i)] != 0) continue;
        const double s = Cz.row(i).head(r).dot(p.head(r));
        if (std::abs(s) <= 1e-14 * pn) continue;
        const double v = ineq_value(i, r, z);
        const double a = s > 0 ? (cu[i] - v) / s : (cl[i] - v) / s;
        if (a < alpha) alpha = a, block = i, block_hard = false, block_side = s > 0 ? 1 : -1;
      }
      alpha = std::max(alpha, 0.0);
      z.head(r) += alpha * p.head(r);
      if (block >= 0) {
        if (block_hard) {
          if (ws_count >= r) {
            // r independent constraints already fix z: a further one is dependent (degenerate).
            status = {StatusCode::MaxIterations, k, "degenerate working set"};
            return it;
          }
          wside[static_cast<std::size_t>(block)] = block_side;
          ws[static_cast<std::size_t>(ws_count++)] = block;
        } else {
          soft[static_cast<std::size_t>(block)] = block_side;
        }
        continue;
      }
    }
    // z is the minimiser for this working set: soft rows back inside leave the objective.
    bool changed = false;
    for (int i = 0; i < ni; ++i) {
      const auto iu = static_cast<std::size_t>(i);
      if (soft[iu] == 0) continue;
      const double v = ineq_value(i, r, z);
      if (soft[iu] > 0 && v < cu[i] - detail::at_tol(cu[i])) {
        soft[iu] = v < cl[i] - detail::at_tol(cl[i]) ? -1 : 0;
        changed = true;
      } else if (soft[iu] < 0 && v > cl[i] + detail::at_tol(cl[i])) {
        soft[iu] = v > cu[i] + detail::at_tol(cu[i]) ? 1 : 0;
        changed = true;
      }
    }
    if (changed) continue;
    // Wrong-signed multipliers: the most negative one leaves.
    int worst = -1;
    double worst_v = tol;
    for (int a = 0; a < ws_count; ++a) {
      const int h = ws[static_cast<std::size_t>(a)];
      const double v = -wside[static_cast<std::size_t>(h)] * lam[a];
      if (v > worst_v) worst_v = v, worst = a;
    }
    if (worst < 0) return it;  // optimal
    wside[static_cast<std::size_t>(ws[static_cast<std::size_t>(worst)])] = 0;
    std::fill(hdep.begin(), hdep.begin() + nh, 0);  // the span shrank: dependence to re-check
    for (int a = worst; a + 1 < ws_count; ++a)
      ws[static_cast<std::size_t>(a)] = ws[static_cast<std::size_t>(a + 1)];
    --ws_count;
  }
  status = {StatusCode::MaxIterations, k, "the active-set method reached its iteration limit"};
  return it;
}

Status HqpSolver::Impl::solve(const Problem& problem, Eigen::Ref<Eigen::VectorXd> qdot) noexcept {
  if (Status s = detail::check_problem(layout, problem, qdot); !s.ok()) {
    if (qdot.size() == n) qdot.setZero();
    return s;
  }
  for (int j = 0; j < n; ++j)
    if (problem.qdot_min[j] > problem.qdot_max[j]) {
      qdot.setZero();
      return {StatusCode::InfeasibleAtLevel, -1,
              "the q̇ bounds are empty (qdot_min > qdot_max for a joint); level -1 is the bounds"};
    }
  max_it = options.max_iterations > 0 ? options.max_iterations : 4 * (n + layout.max_rows()) + 20;
  const double mu2 = std::max(options.damping * options.damping, 1e-14);
  Status status;
  report.iterations = 0;

  // Level "-1": the q̇ bounds; their minimum-norm point starts the cascade.
  for (int j = 0; j < n; ++j) x[j] = std::clamp(0.0, problem.qdot_min[j], problem.qdot_max[j]);
  report.qdot_start = x;
  nh = 0;
  for (int j = 0; j < n; ++j) {
    if (!std::isfinite(problem.qdot_min[j]) && !std::isfinite(problem.qdot_max[j])) continue;
    glo[nh] = problem.qdot_min[j];
    ghi[nh] = problem.qdot_max[j];
    gid[static_cast<std::size_t>(nh)] = j;
    ++nh;
  }
  const int nb = nh;
  // Z = I from here on while z_identity holds: nothing reads Z then (every use is guarded), so it
  // is not written either.
  const bool uniform_wq = (problem.joint_weight.array() == problem.joint_weight[0]).all();
  int r = n;
  bool z_identity = true;

  for (int k = 0; k < levels; ++k) {
    const PriorityLevel& l = problem.level(k);
    const auto ku = static_cast<std::size_t>(k);
    LevelReport& rep = report.levels[ku];
    rep.dof_available = r;
    rep.damping = std::sqrt(mu2);
    rep.iterations = 0;
    rep.code = StatusCode::Ok;
    rep.bound_multiplier.setZero();
    rep.row_multiplier.setZero();

    // This level's rows at x and reduced to Z coordinates (F = A Z, in F's storage: F is only
    // filled once the level is solved): by columns of A for an arm's sizes, where a call of
    // Eigen's blocked kernels costs more than the arithmetic; by those kernels beyond.
    const int m = static_cast<int>(l.A.rows());
    if (m * n > 128) {
      ax.head(m).noalias() = l.A * x;
      if (!z_identity && m > 0) F.topLeftCorner(m, r).noalias() = l.A * Z.leftCols(r);
    } else {
      const double* const ap = l.A.data();
      const Eigen::Index lda = l.A.outerStride();
      double* __restrict axp = ax.data();
      for (int i = 0; i < m; ++i) axp[i] = 0.0;
      for (int j = 0; j < n; ++j) {
        const double* __restrict aj = ap + j * lda;
        const double xj = x[j];
        for (int i = 0; i < m; ++i) axp[i] += aj[i] * xj;
      }
      if (!z_identity) {
        for (int c = 0; c < r; ++c) {
          double* __restrict fc = F.col(c).data();
          for (int i = 0; i < m; ++i) fc[i] = 0.0;
          for (int j = 0; j < n; ++j) {
            const double* __restrict aj = ap + j * lda;
            const double zjc = Z(j, c);
            for (int i = 0; i < m; ++i) fc[i] += aj[i] * zjc;
          }
        }
      }
    }
    int me = 0, ni = 0;
    for (int i = 0; i < m; ++i) {
      if (!detail::row_on(l, i) || l.weight[i] == 0.0) continue;
      const double sw = std::sqrt(l.weight[i]);
      if (detail::is_ineq(l, i)) {
        if (!std::isfinite(l.lower[i]) && !std::isfinite(l.upper[i])) continue;
        in_row[static_cast<std::size_t>(ni)] = i;
        if (z_identity)
          Cz.row(ni) = l.A.row(i);
        else
          Cz.row(ni).head(r) = F.row(i).head(r);
        cv[ni] = ax[i];
        cl[ni] = l.lower[i];
        cu[ni] = l.upper[i];
        cw[ni] = l.weight[i];
        ++ni;
      } else {
        eq_row[static_cast<std::size_t>(me)] = i;
        if (z_identity)
          De.row(me) = sw * l.A.row(i);
        else
          De.row(me).head(r) = sw * F.row(i).head(r);
        te[me] = sw * (l.ydot[i] - ax[i]);
        ++me;
      }
    }

    // sqrt(Σ w r²) at x from the rows just reduced (te = √w (ẏ − a x)); the rows left out have no
    // weight or no finite bound, so no residual.
    double rn = 0.0;
    for (int a = 0; a < me; ++a) rn += te[a] * te[a];
    for (int a = 0; a < ni; ++a) {
      const double o = detail::outside(cv[a], cl[a], cu[a]);
      rn += cw[a] * o * o;
    }
    rep.residual_norm_before = std::sqrt(rn);

    bool level_has_rows = me + ni > 0;
    if (level_has_rows && r > 0) {
      // Hard constraints in Z coordinates, and where each id sits now.
      // The q̇ bounds come first (nb of them), the rows of higher levels after.
      if (z_identity) {
        for (int h = 0; h < nh; ++h) {
          const int id = gid[static_cast<std::size_t>(h)];
          if (id < n) {
            Gt.col(h).setZero();
            Gt(id, h) = 1.0;
          } else {
            Gt.col(h) = G.row(h).transpose();
          }
        }
      } else if (nh > nb)
        Gt.block(0, nb, r, nh - nb).noalias() =
            Z.leftCols(r).transpose() * G.middleRows(nb, nh - nb).transpose();
      if (nh > nb) gv.segment(nb, nh - nb).noalias() = G.middleRows(nb, nh - nb) * x;
      for (int h = 0; h < nh; ++h) {
        const int id = gid[static_cast<std::size_t>(h)];
        unit[static_cast<std::size_t>(h)] = z_identity && id < n ? id : -1;
        if (id < n) {
          if (!z_identity) Gt.col(h).head(r) = Z.row(id).head(r).transpose();
          gv[h] = x[id];
        }
        pos_of_id[static_cast<std::size_t>(id)] = h;
      }
      // Base factor: L0 L0ᵀ = μ² ZᵀWqZ, then the equality rows by one Householder QR
      // (H0 = L, g0 = c).
      auto H0m = H0.topLeftCorner(r, r);
      H0m.setZero();
      if (z_identity || uniform_wq) {
        for (int j = 0; j < r; ++j)
          H0m(j, j) = std::sqrt(mu2 * problem.joint_weight[z_identity ? j : 0]);
      } else {
        auto Ym = Y.topLeftCorner(n, r);
        for (int c = 0; c < r; ++c)
          for (int j = 0; j < n; ++j) Ym(j, c) = std::sqrt(problem.joint_weight[j]) * Z(j, c);
        H0m.noalias() = Ym.transpose() * Ym;
        H0m *= mu2;
        if (!dense::cholesky(H0m)) {
          if (status.ok()) status = {StatusCode::Singular, k, "the joint-weight metric lost rank"};
          break;
        }
        for (int c = 1; c < r; ++c) H0m.col(c).head(c).setZero();
      }
      g0.head(r).setZero();
      zu0_valid = false;
      std::fill(yc_valid.begin(), yc_valid.begin() + nh, 0);
      householder_add_rows(H0m.data(), H0.outerStride(), r, De.data(), De.outerStride(), me,
                           g0.data(), te.data());
      Status ls;
      rep.iterations = solve_level(k, r, ni, ls);
      rep.code = ls.code;
      report.iterations += rep.iterations;
      if (!ls.ok() && status.ok()) status = ls;
      if (ls.code == StatusCode::Singular) {
        z.head(r).setZero();
      }
      // Remember the active sets for the next cycle; report the multipliers.
      warm_count[ku] = 0;
      for (int a = 0; a < ws_count; ++a) {
        const int h = ws[static_cast<std::size_t>(a)];
        const int id = gid[static_cast<std::size_t>(h)];
        warm_ids[ku][static_cast<std::size_t>(warm_count[ku])] = id;
        warm_sides[ku][static_cast<std::size_t>(warm_count[ku])] =
            wside[static_cast<std::size_t>(h)];
        ++warm_count[ku];
        if (ls.ok()) {
          if (id < n)
            rep.bound_multiplier[id] = lam[a];
          else
            rep.row_multiplier[id - n] = lam[a];
        }
        wside[static_cast<std::size_t>(h)] = 0;
      }
      std::fill(warm_soft[ku].begin(), warm_soft[ku].end(), 0);
      for (int i = 0; i < ni; ++i)
        warm_soft[ku][static_cast<std::size_t>(in_row[static_cast<std::size_t>(i)])] =
            soft[static_cast<std::size_t>(i)];
      warm_valid[ku] = ls.ok() ? 1 : 0;
      for (int h = 0; h < nh; ++h)
        pos_of_id[static_cast<std::size_t>(gid[static_cast<std::size_t>(h)])] = -1;
      if (z_identity) {
        x += z.head(n);
      } else {
        double* __restrict xp = x.data();
        for (int c = 0; c < r; ++c) {
          const double* __restrict zc = Z.col(c).data();
          const double zv = z[c];
          for (int j = 0; j < n; ++j) xp[j] += zc[j] * zv;
        }
      }
      // Keep the hard bounds exact against rounding.
      for (int j = 0; j < n; ++j) x[j] = std::clamp(x[j], problem.qdot_min[j], problem.qdot_max[j]);
    }
    rep.qdot = x;

    // What this level keeps for the ones below. Its equality rows are fixed at the values reached
    // (the null space shrinks), and so are the inequality rows it could not satisfy (violated
    // beyond the feasibility tolerance): the level's optimum fixes their values, and their
    // normals, with the active bounds', are nearly dependent (the level's own stationarity), so
    // as hard constraints they would make the working sets below degenerate. Every other
    // inequality row becomes a hard constraint, one the damping left just outside its bound with
    // that bound relaxed to the value reached: fixing it as an equality would take away the
    // half-space inside the bound that the levels below may need. All of it holds at x, so every
    // lower level is feasible, and none can degrade this one.
    int mf = 0;
    bool violated = false;
    const bool last = k + 1 == levels;  // no level below needs the null space or the rows
    // The fixed rows: into T's columns directly while Z = I, else into F for T = (F Z)ᵀ.
    const auto fix_row = [&](int i) {
      if (z_identity)
        Tq.col(mf).head(n) = l.A.row(i).transpose();
      else
        F.row(mf) = l.A.row(i);
      ++mf;
    };
    if (!last)
      for (int a = 0; a < me; ++a) fix_row(eq_row[static_cast<std::size_t>(a)]);
    for (int a = 0; a < ni; ++a) {
      const int i = in_row[static_cast<std::size_t>(a)];
      const double v = l.A.row(i).dot(x);
      const double b = v < l.lower[i] ? l.lower[i] : l.upper[i];
      if (detail::outside(v, l.lower[i], l.upper[i]) != 0.0 &&
          std::abs(v - b) > options.feasibility_tolerance * (1.0 + std::abs(b))) {
        violated = true;
        if (!last) fix_row(i);
      } else if (!last) {
        G.row(nh) = l.A.row(i);
        glo[nh] = std::min(l.lower[i], v);
        ghi[nh] = std::max(l.upper[i], v);
        gid[static_cast<std::size_t>(nh)] = n + level_offset[ku] + i;
        ++nh;
      }
    }
    if (violated && status.ok())
      status = {StatusCode::InfeasibleAtLevel, k,
                "inequality rows of this level cannot all hold given the higher levels and the q̇ "
                "bounds; q̇ minimises their weighted violation"};
    if (mf > 0 && r > 0 && k + 1 < levels) {
      auto T = Tq.topLeftCorner(r, mf);
      if (!z_identity) T.noalias() = Z.leftCols(r).transpose() * F.topRows(mf).transpose();
      const int rank = nullspace_update(T, Z.leftCols(r), z_identity, options.rank_threshold, tmp,
                                        Y.topLeftCorner(r, r), S.topLeftCorner(n, r));
      r -= rank;
      z_identity = z_identity && rank == 0;
    }
  }
  qdot = x;
  detail::final_report(problem, qdot, report);
  return status;
}

HqpSolver::HqpSolver(const ProblemLayout& layout, HqpOptions options)
    : impl_(std::make_unique<Impl>(layout, options)) {}
HqpSolver::~HqpSolver() = default;
Status HqpSolver::solve(const Problem& problem, Eigen::Ref<Eigen::VectorXd> qdot) noexcept {
  return impl_->solve(problem, qdot);
}
const Report& HqpSolver::report() const noexcept { return impl_->report; }
HqpOptions& HqpSolver::options() noexcept { return impl_->options; }
void HqpSolver::reset_warm_start() noexcept {
  std::fill(impl_->warm_valid.begin(), impl_->warm_valid.end(), 0);
}

}  // namespace itasc::solver
