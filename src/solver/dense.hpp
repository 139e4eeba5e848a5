// Small dense kernels on preallocated storage (no allocation, no exception). Matrices are blocks
// of column-major Eigen matrices, so a kernel works on any leading part of a larger buffer.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace itasc::solver::dense {

using MatRef = Eigen::Ref<Eigen::MatrixXd>;
using VecRef = Eigen::Ref<Eigen::VectorXd>;

// One-sided (Hestenes) Jacobi SVD of the m x c matrix M, in place: afterwards M holds U Σ
// (column j = σ_j u_j, in no particular order) and V (c x c) the accumulated rotations, so that
// M_in = M_out Vᵀ. Accurate for small singular values, which the damping rule and the
// thresholded null space depend on. Returns the number of sweeps, or -1 without convergence.
inline int jacobi_svd(MatRef M, MatRef V, int max_sweeps = 80) noexcept {
  const Eigen::Index m = M.rows(), c = M.cols();
  V.setIdentity();
  constexpr double tol = 4.0 * 2.220446049250313e-16;
  // Columns at rounding-noise level (null directions) are not rotated: their angle is noise.
  const double noise = tol * tol * M.squaredNorm();
  for (int sweep = 1; sweep <= max_sweeps; ++sweep) {
    bool rotated = false;
    for (Eigen::Index i = 0; i + 1 < c; ++i) {
      double* mi = M.col(i).data();
      for (Eigen::Index j = i + 1; j < c; ++j) {
        double* mj = M.col(j).data();
        double a = 0.0, b = 0.0, g = 0.0;
        for (Eigen::Index k = 0; k < m; ++k) {
          a += mi[k] * mi[k];
          b += mj[k] * mj[k];
          g += mi[k] * mj[k];
        }
        if (g == 0.0 || std::abs(g) <= tol * std::sqrt(a * b) || std::min(a, b) <= noise) continue;
        rotated = true;
        const double zeta = (b - a) / (2.0 * g);
        const double t = std::copysign(1.0, zeta) / (std::abs(zeta) + std::sqrt(1.0 + zeta * zeta));
        const double cs = 1.0 / std::sqrt(1.0 + t * t);
        const double sn = cs * t;
        for (Eigen::Index k = 0; k < m; ++k) {
          const double x = mi[k], y = mj[k];
          mi[k] = cs * x - sn * y;
          mj[k] = sn * x + cs * y;
        }
        double* vi = V.col(i).data();
        double* vj = V.col(j).data();
        for (Eigen::Index k = 0; k < c; ++k) {
          const double x = vi[k], y = vj[k];
          vi[k] = cs * x - sn * y;
          vj[k] = sn * x + cs * y;
        }
      }
    }
    if (!rotated) return sweep;
  }
  return -1;
}

// Householder QR with column pivoting of T (rows >= cols), in place: T Π = Q R. R is left in
// the upper triangle, the reflectors H_k = I − τ_k v vᵀ (v[0] = 1 implicit) below it, perm[k]
// is the original column now at k. Pivoting puts the large columns first, which both reveals
// rank and makes the Jacobi sweeps on R converge in fewer sweeps.
inline void householder_qr(MatRef T, VecRef tau, int* perm) noexcept {
  const Eigen::Index rows = T.rows(), cols = T.cols();
  for (Eigen::Index j = 0; j < cols; ++j) perm[j] = static_cast<int>(j);
  for (Eigen::Index k = 0; k < cols; ++k) {
    Eigen::Index best = k;
    double best_n = -1.0;
    for (Eigen::Index j = k; j < cols; ++j) {
      const double nj = T.col(j).tail(rows - k).squaredNorm();
      if (nj > best_n) best_n = nj, best = j;
    }
    if (best != k) {
      T.col(k).swap(T.col(best));
      std::swap(perm[k], perm[best]);
    }
    double* x = T.col(k).data() + k;
    const Eigen::Index len = rows - k;
    double tail = 0.0;
    for (Eigen::Index i = 1; i < len; ++i) tail += x[i] * x[i];
    if (tail == 0.0) {  // already upper triangular here: H = I
      tau[k] = 0.0;
      continue;
    }
    const double alpha = std::sqrt(x[0] * x[0] + tail);
    const double beta = x[0] >= 0.0 ? -alpha : alpha;
    const double inv = 1.0 / (x[0] - beta);
    for (Eigen::Index i = 1; i < len; ++i) x[i] *= inv;
    const double t = (beta - x[0]) / beta;
    tau[k] = t;
    x[0] = beta;
    for (Eigen::Index j = k + 1; j < cols; ++j) {
      double* y = T.col(j).data() + k;
      double s = y[0];
      for (Eigen::Index i = 1; i < len; ++i) s += x[i] * y[i];
      s *= t;
      y[0] -= s;
      for (Eigen::Index i = 1; i < len; ++i) y[i] -= s * x[i];
    }
  }
}

// x <- H_k x for the reflector stored in column k of T.
inline void apply_reflector(const MatRef& T, double tau, Eigen::Index k, double* x) noexcept {
  if (tau == 0.0) return;
  const double* v = T.col(k).data() + k;
  const Eigen::Index len = T.rows() - k;
  double s = x[k];
  for (Eigen::Index i = 1; i < len; ++i) s += v[i] * x[k + i];
  s *= tau;
  x[k] -= s;
  for (Eigen::Index i = 1; i < len; ++i) x[k + i] -= s * v[i];
}

// x <- Q x and x <- Qᵀ x (x has T.rows() entries), Q from householder_qr().
inline void apply_q(const MatRef& T, const VecRef& tau, double* x) noexcept {
  for (Eigen::Index k = T.cols() - 1; k >= 0; --k) apply_reflector(T, tau[k], k, x);
}
inline void apply_qt(const MatRef& T, const VecRef& tau, double* x) noexcept {
  for (Eigen::Index k = 0; k < T.cols(); ++k) apply_reflector(T, tau[k], k, x);
}

// Z <- Z Q (Z has T.rows() columns).
inline void apply_q_right(const MatRef& T, const VecRef& tau, MatRef Z) noexcept {
  for (Eigen::Index k = 0; k < T.cols(); ++k) {
    const double t = tau[k];
    if (t == 0.0) continue;
    const double* v = T.col(k).data() + k;
    const Eigen::Index len = T.rows() - k;
    for (Eigen::Index row = 0; row < Z.rows(); ++row) {
      double s = Z(row, k);
      for (Eigen::Index i = 1; i < len; ++i) s += Z(row, k + i) * v[i];
      s *= t;
      Z(row, k) -= s;
      for (Eigen::Index i = 1; i < len; ++i) Z(row, k + i) -= s * v[i];
    }
  }
}

// Column count up to which jacobi_small() works (its scratch lives on the stack).
constexpr int kJacobiMaxCols = 256;

// jacobi_svd for small factors, faster by three changes that keep its rotations: the column
// norms are carried through a sweep (a' = a − t g, b' = b + t g; refreshed at every sweep so
// they never drift); the pairs run in round-robin order, so that each round has c/2 disjoint
// pairs whose angles (divisions and square roots) the processor computes side by side; and V is
// optional: rows of M from `data_rows` on are rotated along but take no part in the angles, so
// a vector stored there receives Vᵀ without V being formed. Returns the sweeps, -1 without
// convergence, -2 if M has more than kJacobiMaxCols columns.
namespace detail {
// The sweeps on raw storage: M (rows x c, leading dimension ldm), V (c x c, ldv). kN > 0 fixes
// c = data_rows = kN and rows = kN + kExtra at compile time, so that the short loops unroll.
template <bool kAccumulate, int kN, int kExtra>
int jacobi_core(double* M, Eigen::Index ldm, Eigen::Index rows_rt, Eigen::Index data_rt,
                Eigen::Index c_rt, double* V, Eigen::Index ldv, int max_sweeps) noexcept {
  const Eigen::Index rows = kN > 0 ? kN + kExtra : rows_rt;
  const Eigen::Index data_rows = kN > 0 ? kN : data_rt;
  const Eigen::Index c = kN > 0 ? kN : c_rt;
  if constexpr (kAccumulate) {
    for (Eigen::Index j = 0; j < c; ++j)
      for (Eigen::Index i = 0; i < c; ++i) V[j * ldv + i] = i == j ? 1.0 : 0.0;
  }
  if (c < 2) return 1;
  double nrm[kJacobiMaxCols];
  int ring[kJacobiMaxCols];
  struct Rot {
    int i, j;
    double cs, sn, tg;
  } rot[kJacobiMaxCols / 2];
  const int ce = static_cast<int>(c + (c & 1));  // an odd count plays against a bye
  constexpr double tol = 4.0 * 2.220446049250313e-16;
  double total = 0.0;
  for (Eigen::Index j = 0; j < c; ++j)
    for (Eigen::Index k = 0; k < data_rows; ++k) total += M[j * ldm + k] * M[j * ldm + k];
  const double noise = tol * tol * total;
  for (int sweep = 1; sweep <= max_sweeps; ++sweep) {
    for (Eigen::Index j = 0; j < c; ++j) {
      double sq = 0.0;
#pragma GCC unroll 8
      for (Eigen::Index k = 0; k < data_rows; ++k) sq += M[j * ldm + k] * M[j * ldm + k];
      nrm[j] = sq;
    }
    for (int i = 0; i < ce; ++i) ring[i] = i;
    bool rotated = false, large = false;
    for (int round = 0; round + 1 < ce; ++round) {
      int nr = 0;
      for (int pair = 0; pair < ce / 2; ++pair) {
        int i = ring[pair], j = ring[ce - 1 - pair];
        if (i >= c || j >= c) continue;
        if (i > j) std::swap(i, j);
        const double* mi = M + i * ldm;
        const double* mj = M + j * ldm;
        const double a = nrm[i], b = nrm[j];
        double g = 0.0;
#pragma GCC unroll 8
        for (Eigen::Index k = 0; k < data_rows; ++k) g += mi[k] * mj[k];
        if (g == 0.0 || g * g <= tol * tol * a * b || std::min(a, b) <= noise) continue;
        large = large || g * g > 1e-16 * a * b;
        // The angle of jacobi_svd (t = tan θ = sign(ζ) / (|ζ| + √(1 + ζ²)), ζ = (b − a) / 2g)
        // with two square roots and one division: with D = b − a, h = √(D² + 4g²),
        // u = |D| + h: t = 2g sign(D) / u, cos θ = u / √(2hu), and t g = 4 g² sign(D) h / (2hu).
        const double D = b - a;
        const double sg = std::copysign(1.0, D);
        const double h = std::sqrt(D * D + 4.0 * g * g);
        const double u = std::abs(D) + h;
        const double p = 1.0 / std::sqrt(2.0 * h * u);
        rot[nr++] = {i, j, u * p, 2.0 * g * sg * p, 4.0 * g * g * sg * h * p * p};
      }
      for (int q = 0; q < nr; ++q) {
        const Rot& R = rot[q];
        double* __restrict mi = M + R.i * ldm;
        double* __restrict mj = M + R.j * ldm;
#pragma GCC unroll 9
        for (Eigen::Index k = 0; k < rows; ++k) {
          const double x = mi[k], y = mj[k];
          mi[k] = R.cs * x - R.sn * y;
          mj[k] = R.sn * x + R.cs * y;
        }
        nrm[R.i] -= R.tg;
        nrm[R.j] += R.tg;
        if constexpr (kAccumulate) {
          double* __restrict vi = V + R.i * ldv;
          double* __restrict vj = V + R.j * ldv;
#pragma GCC unroll 8
          for (Eigen::Index k = 0; k < c; ++k) {
            const double x = vi[k], y = vj[k];
            vi[k] = R.cs * x - R.sn * y;
            vj[k] = R.sn * x + R.cs * y;
          }
        }
      }
      rotated = rotated || nr > 0;
      // Round-robin: ring[0] stays, the others move one place.
      const int last = ring[ce - 1];
      for (int h = ce - 1; h > 1; --h) ring[h] = ring[h - 1];
      ring[1] = last;
    }
    // Rotations by angles below 1e-8 leave couplings of order 1e-16 (quadratic convergence):
    // below tol, so the sweep that would only confirm it is skipped.
    if (!rotated || !large) return sweep;
  }
  return -1;
}

template <bool kAccumulate, int kExtra>
int jacobi_dispatch(MatRef M, Eigen::Index data_rows, double* V, Eigen::Index ldv,
                    int max_sweeps) noexcept {
  const Eigen::Index c = M.cols();
  if (c > kJacobiMaxCols) return -2;
  double* m = M.data();
  const Eigen::Index ld = M.outerStride(), rows = M.rows();
  if (data_rows == c && rows == c + kExtra) {  // square data: sizes of arms and tasks unroll
    switch (c) {
      case 2: return jacobi_core<kAccumulate, 2, kExtra>(m, ld, 0, 0, 0, V, ldv, max_sweeps);
      case 3: return jacobi_core<kAccumulate, 3, kExtra>(m, ld, 0, 0, 0, V, ldv, max_sweeps);
      case 4: return jacobi_core<kAccumulate, 4, kExtra>(m, ld, 0, 0, 0, V, ldv, max_sweeps);
      case 5: return jacobi_core<kAccumulate, 5, kExtra>(m, ld, 0, 0, 0, V, ldv, max_sweeps);
      case 6: return jacobi_core<kAccumulate, 6, kExtra>(m, ld, 0, 0, 0, V, ldv, max_sweeps);
      case 7: return jacobi_core<kAccumulate, 7, kExtra>(m, ld, 0, 0, 0, V, ldv, max_sweeps);
      case 8: return jacobi_core<kAccumulate, 8, kExtra>(m, ld, 0, 0, 0, V, ldv, max_sweeps);
      default: break;
    }
  }
  return jacobi_core<kAccumulate, 0, 0>(m, ld, rows, data_rows, c, V, ldv, max_sweeps);
}
}  // namespace detail

// M = U Σ Vᵀ as jacobi_svd, with V (c x c) formed.
inline int jacobi_svd_small(MatRef M, MatRef V, int max_sweeps = 80) noexcept {
  return detail::jacobi_dispatch<true, 0>(M, M.rows(), V.data(), V.outerStride(), max_sweeps);
}
// The first data_rows rows of M as jacobi_svd, without V; the rows below receive Vᵀ (for a
// k x k factor with one carried row, M is (k + 1) x k).
inline int jacobi_svd_carry(MatRef M, Eigen::Index data_rows, int max_sweeps = 80) noexcept {
  return detail::jacobi_dispatch<false, 1>(M, data_rows, nullptr, 0, max_sweeps);
}

// Modified Gram-Schmidt with one reorthogonalisation: W (n x r, full column rank) = Q R, Q
// overwrites W, R (r x r) upper triangular. Returns false if a column is numerically dependent.
inline bool mgs_qr(MatRef W, MatRef R) noexcept {
  const Eigen::Index r = W.cols();
  R.setZero();
  for (Eigen::Index j = 0; j < r; ++j) {
    for (int pass = 0; pass < 2; ++pass) {
      for (Eigen::Index i = 0; i < j; ++i) {
        const double d = W.col(i).dot(W.col(j));
        R(i, j) += d;
        W.col(j) -= d * W.col(i);
      }
    }
    const double nrm = W.col(j).norm();
    if (!(nrm > 0.0)) return false;
    R(j, j) = nrm;
    W.col(j) /= nrm;
  }
  return true;
}

// In-place Cholesky H = L Lᵀ of the leading k x k part (lower triangle used and overwritten).
inline bool cholesky(MatRef H) noexcept {
  const Eigen::Index k = H.rows();
  for (Eigen::Index j = 0; j < k; ++j) {
    double d = H(j, j);
    for (Eigen::Index p = 0; p < j; ++p) d -= H(j, p) * H(j, p);
    if (!(d > 0.0)) return false;
    d = std::sqrt(d);
    H(j, j) = d;
    for (Eigen::Index i = j + 1; i < k; ++i) {
      double s = H(i, j);
      for (Eigen::Index p = 0; p < j; ++p) s -= H(i, p) * H(j, p);
      H(i, j) = s / d;
    }
  }
  return true;
}

// Least-squares updating: L (lower, k x k, L = Rᵀ of a QR factor) and c (k, = Qᵀ t) absorb one
// more row d with target t by Givens rotations, so that L Lᵀ += d dᵀ stays accurate (no normal
// equations). d and t are destroyed. L's diagonal must be positive.
inline void givens_add_row(MatRef L, VecRef c, VecRef d, double t) noexcept {
  const Eigen::Index k = L.rows();
  for (Eigen::Index j = 0; j < k; ++j) {
    const double b = d[j];
    if (b == 0.0) continue;
    const double a = L(j, j);
    const double rho = std::hypot(a, b);
    const double cs = a / rho, sn = b / rho;
    L(j, j) = rho;
    double* lj = L.col(j).data();
    for (Eigen::Index i = j + 1; i < k; ++i) {
      const double x = lj[i], y = d[i];
      lj[i] = cs * x + sn * y;
      d[i] = -sn * x + cs * y;
    }
    const double x = c[j];
    c[j] = cs * x + sn * t;
    t = -sn * x + cs * t;
  }
}

// x <- L⁻¹ x and x <- L⁻ᵀ x with the factor from cholesky().
inline void solve_lower(const MatRef& L, VecRef x) noexcept {
  const Eigen::Index k = L.rows();
  for (Eigen::Index i = 0; i < k; ++i) {
    double s = x[i];
    for (Eigen::Index p = 0; p < i; ++p) s -= L(i, p) * x[p];
    x[i] = s / L(i, i);
  }
}
inline void solve_lower_transpose(const MatRef& L, VecRef x) noexcept {
  const Eigen::Index k = L.rows();
  for (Eigen::Index i = k - 1; i >= 0; --i) {
    double s = x[i];
    for (Eigen::Index p = i + 1; p < k; ++p) s -= L(p, i) * x[p];
    x[i] = s / L(i, i);
  }
}

// Householder QR with column pivoting of T (r x c), in place, for the null space of Tᵀ:
// on return the first `rank` columns of Q span range(T); Q is applied to Z (n x r) from the
// right so that Z's columns rank..r-1 span Z·null(Tᵀ). Returns the rank (diagonal of R above
// `threshold`).
inline int pivoted_qr_nullspace(MatRef T, MatRef Z, double threshold) noexcept {
  const Eigen::Index r = T.rows(), c = T.cols();
  const Eigen::Index steps = std::min(r, c);
  int rank = 0;
  for (Eigen::Index k = 0; k < steps; ++k) {
    // Pivot: the remaining column with the largest remaining norm (recomputed: sizes are small).
    Eigen::Index best = k;
    double best_n = -1.0;
    for (Eigen::Index j = k; j < c; ++j) {
      const double nj = T.col(j).tail(r - k).squaredNorm();
      if (nj > best_n) best_n = nj, best = j;
    }
    if (std::sqrt(best_n) <= threshold) break;
    if (best != k) T.col(k).swap(T.col(best));
    // Householder vector v with v[0] = 1 stored below the diagonal.
    auto x = T.col(k).tail(r - k);
    const double alpha = x.norm();
    const double beta = x[0] >= 0.0 ? -alpha : alpha;
    const double v0 = x[0] - beta;
    x.tail(r - k - 1) /= v0;
    const double tk = -v0 / beta;  // tau = (beta - x0) / beta
    x[0] = beta;
    // Apply H = I - tau v vᵀ to the remaining columns.
    for (Eigen::Index j = k + 1; j < c; ++j) {
      auto y = T.col(j).tail(r - k);
      double s = y[0];
      for (Eigen::Index i = 1; i < r - k; ++i) s += x[i] * y[i];
      s *= tk;
      y[0] -= s;
      for (Eigen::Index i = 1; i < r - k; ++i) y[i] -= s * x[i];
    }
    // Z <- Z H (columns k..r-1 of Z).
    for (Eigen::Index row = 0; row < Z.rows(); ++row) {
      double s = Z(row, k);
      for (Eigen::Index i = 1; i < r - k; ++i) s += Z(row, k + i) * x[i];
      s *= tk;
      Z(row, k) -= s;
      for (Eigen::Index i = 1; i < r - k; ++i) Z(row, k + i) -= s * x[i];
    }
    ++rank;
  }
  return rank;
}

}  // namespace itasc::solver::dense
