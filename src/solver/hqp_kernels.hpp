// Dense kernels of the HQP active set on raw column-major storage (no allocation, no exception):
// a factor L absorbing rows (Givens rotations one row at a time, Householder reflections for a
// block), triangular solves by columns with precomputed reciprocals, and the null-space update
// of a level. Sizes up to 8 are fixed at compile time so that the short loops unroll; the solver
// calls them in its innermost loops, where an Eigen::Ref per call costs more than the arithmetic.
// Tested against Eigen in tests/solver/test_dense.cpp.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace itasc::solver::dense {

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

// Least-squares updating: L (lower, k x k, L = Rᵀ of a QR factor, positive diagonal) and c (k,
// = Qᵀ t) absorb one more row d with target t by Givens rotations, so that L Lᵀ += d dᵀ and
// L c += d t stay accurate (no normal equations); d is destroyed. sqrt(a² + b²) instead of hypot:
// the entries are far from overflow (L's diagonal is >= damping·sqrt(w_q), rows are task
// Jacobians); the plane rotation on unaliased columns, so that it vectorises.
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
inline void givens_add_row(MatRef L, VecRef c, VecRef d, double t) noexcept {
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
inline void householder_add_rows(double* L, Eigen::Index ldl, int r, double* B, Eigen::Index ldb,
                                 int mb, double* c, double* __restrict t) noexcept {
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
// rather than by rows), on raw column-major storage (leading dimension ld): in the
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
// Z·null(Tᵀ). Z = I (z_identity, n == r) takes Q's columns, formed from e_j by the reflectors.
// Otherwise the rank reflectors are applied to Z from the right in their compact form (two
// products, O(rank n r)) and the first rank columns dropped: forming Q[:, rank:] and the product
// Z Q[:, rank:] cost O(n r²), cubic in the joints (the 112-joint scaling case of
// bench/bench_scaling.cpp spent most of a 6-level solve there). tau: r entries; Qs (r x r) and
// Ws (n x r): scratch. Returns the rank.
inline int nullspace_update(MatRef T, MatRef Z, bool z_identity, double threshold, VecRef tau,
                            MatRef Qs, MatRef Ws) noexcept {
  const Eigen::Index r = T.rows(), c = T.cols();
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
  if (z_identity) {
    // Q[:, rank + jj] = H_0 H_1 ... H_{rank-1} e_{rank + jj}, into Z's columns.
    const Eigen::Index ldq = Z.outerStride();
    double* const qp = Z.data();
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
    return rank;
  }
  // Z Q = Z H_0 H_1 ... H_{rank-1} = Z - W Vᵀ (H_j = I - tau_j u_j u_jᵀ, V = [u_0 .. u_{rank-1}]
  // unit lower trapezoidal), W_j = tau_j (Z u_j - sum_{i<j} W_i u_iᵀu_j): two matrix products
  // and a rank x rank correction. Only the columns rank..r-1 of Z Q are kept.
  auto V = Qs.topLeftCorner(r, rank);
  for (Eigen::Index j = 0; j < rank; ++j) {
    const double* __restrict v = tp + j * ldt + j;
    for (Eigen::Index i = 0; i < j; ++i) V(i, j) = 0.0;
    V(j, j) = 1.0;
    for (Eigen::Index i = j + 1; i < r; ++i) V(i, j) = v[i - j];
  }
  auto W = Ws.middleCols(keep, rank);
  W.noalias() = Z.leftCols(r) * V;
  for (Eigen::Index j = 0; j < rank; ++j) {
    for (Eigen::Index i = 0; i < j; ++i) W.col(j) -= W.col(i) * V.col(i).dot(V.col(j));
    W.col(j) *= tv[j];
  }
  auto out = Ws.leftCols(keep);
  out = Z.middleCols(rank, keep);
  out.noalias() -= W * V.bottomRows(keep).transpose();
  Z.leftCols(keep) = out;
  return rank;
}

}  // namespace itasc::solver::dense
