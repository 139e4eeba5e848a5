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
