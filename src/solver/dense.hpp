// Small dense kernels on preallocated storage (no allocation, no exception). Matrices are blocks
// of column-major Eigen matrices, so a kernel works on any leading part of a larger buffer.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace itasc::solver::dense {

using MatRef = Eigen::Ref<Eigen::MatrixXd>;
using VecRef = Eigen::Ref<Eigen::VectorXd>;

// Householder QR with column pivoting of T (rows >= cols), in place: T Π = Q R. R is left in
// the upper triangle, the reflectors H_k = I − τ_k v vᵀ (v[0] = 1 implicit) below it, perm[k]
// is the original column now at k. Pivoting puts the large columns first, which both reveals
// rank and makes the Jacobi sweeps on R converge in fewer sweeps. pivot = false: Π = I (a factor
// whose smallest singular value is certified does not need the ordering).
inline void householder_qr(MatRef T, VecRef tau, int* perm, bool pivot = true) noexcept {
  const Eigen::Index rows = T.rows(), cols = T.cols();
  // Remaining column norms², downdated after each step (n² −= r_kj²) and recomputed where the
  // downdate has cancelled most of the value (LAPACK's safeguard); beyond kMax: recomputed.
  constexpr Eigen::Index kMax = 256;
  double nrm[kMax], orig[kMax];
  const bool carry = cols <= kMax;
  for (Eigen::Index j = 0; j < cols; ++j) {
    perm[j] = static_cast<int>(j);
    if (carry && pivot) nrm[j] = orig[j] = T.col(j).squaredNorm();
  }
  for (Eigen::Index k = 0; k < cols; ++k) {
    Eigen::Index best = k;
    double best_n = -1.0;
    for (Eigen::Index j = k; pivot && j < cols; ++j) {
      if (carry && k > 0) {
        const double r = T(k - 1, j);
        nrm[j] -= r * r;
        if (nrm[j] <= 1e-8 * orig[j]) nrm[j] = orig[j] = T.col(j).tail(rows - k).squaredNorm();
      }
      const double nj = carry ? nrm[j] : T.col(j).tail(rows - k).squaredNorm();
      if (nj > best_n) best_n = nj, best = j;
    }
    if (best != k) {
      T.col(k).swap(T.col(best));
      std::swap(perm[k], perm[best]);
      if (carry) std::swap(nrm[k], nrm[best]), std::swap(orig[k], orig[best]);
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

// Column count up to which jacobi_svd() works (its scratch lives on the stack).
constexpr int kJacobiMaxCols = 256;

namespace detail {
// (x, y) <- (c x − s y, s x + c y) over n entries; kN > 0 fixes n so that the loop unrolls.
template <int kN>
inline void rotate_pair(double* __restrict x, double* __restrict y, Eigen::Index n_rt, double cs,
                        double sn) noexcept {
  const Eigen::Index n = kN > 0 ? kN : n_rt;
#pragma GCC unroll 9
  for (Eigen::Index k = 0; k < n; ++k) {
    const double a = x[k], b = y[k];
    x[k] = cs * a - sn * b;
    y[k] = sn * a + cs * b;
  }
}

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
        rotate_pair<(kN > 0 ? kN + kExtra : 0)>(M + R.i * ldm, M + R.j * ldm, rows, R.cs, R.sn);
        nrm[R.i] -= R.tg;
        nrm[R.j] += R.tg;
        if constexpr (kAccumulate) rotate_pair<kN>(V + R.i * ldv, V + R.j * ldv, c, R.cs, R.sn);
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

// One-sided (Hestenes) Jacobi SVD of the m x c matrix M, in place: column pairs are rotated
// until they are orthogonal, so that M V = U Σ (column j of M becomes σ_j u_j, in no particular
// order) with V the accumulated rotations. Accurate for small singular values, which the
// damping rule and the thresholded null space depend on. Three changes make it fast on the
// small factors it is given: the column norms are carried through a sweep (a' = a − t g,
// b' = b + t g; refreshed at every sweep so they never drift); the pairs run in round-robin
// order, so that each round has c/2 disjoint pairs whose angles (divisions and square roots) the
// processor computes side by side; and V is optional: rows of M from `data_rows` on are rotated
// along but take no part in the angles, so a row vector zᵀ stored there becomes zᵀ V without V
// being formed. Returns the sweeps, -1 without convergence, -2 beyond kJacobiMaxCols columns.
inline int jacobi_svd(MatRef M, MatRef V, int max_sweeps = 80) noexcept {
  return detail::jacobi_dispatch<true, 0>(M, M.rows(), V.data(), V.outerStride(), max_sweeps);
}
// The first data_rows rows of M as jacobi_svd, without V; the rows below receive zᵀ V (for a
// k x k factor with one carried row, M is (k + 1) x k).
inline int jacobi_svd_carry(MatRef M, Eigen::Index data_rows, int max_sweeps = 80) noexcept {
  return detail::jacobi_dispatch<false, 1>(M, data_rows, nullptr, 0, max_sweeps);
}

// Modified Gram-Schmidt with one reorthogonalisation: W (n x r, full column rank) = Q R, Q
// overwrites W, R (r x r) upper triangular, positive diagonal. Returns false if a column is
// exactly dependent (nothing left after orthogonalisation); a nearly dependent one is the
// caller's to keep out (WDLS gives it an orthonormal basis scaled by positive joint weights).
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

namespace detail {
// The largest eigenvalue θ of the symmetric positive semidefinite k x k matrix K (packed,
// column-major), certified to a relative `tol`: by Gershgorin's discs (θ ∈ [max K_ii,
// max K_ii + ρ_i], tight when K is nearly diagonal), else, if max_iter > 0, by power iteration
// with the Kato-Temple bound, the gap to the second eigenvalue bounded through
// θ₂ <= trace K − θ: a unit x with Rayleigh quotient ρ and residual η brackets
// θ ∈ [ρ, ρ + η² / (2ρ − trace K)] once 2ρ > trace K. False when neither closes (the two largest
// eigenvalues nearly equal). x, y: scratch of k entries.
template <int kN>
bool largest_eigenvalue(const double* __restrict K, int k_rt, double tol, int max_iter,
                        double* x, double* y, double& theta) noexcept {
  const int k = kN > 0 ? kN : k_rt;
  int best = 0;
  double trace = 0.0, top = 0.0;
  for (int i = 0; i < k; ++i) {
    const double* col = K + i * k;  // symmetric: column i is row i
    double off = 0.0;
    for (int j = 0; j < k; ++j) off += std::abs(col[j]);
    off -= std::abs(col[i]);
    trace += col[i];
    top = std::max(top, col[i] + off);
    if (col[i] > K[best * k + best]) best = i;
  }
  const double lo = K[best * k + best];
  if (!(lo > 0.0)) return false;
  if (top - lo <= tol * lo) {
    theta = lo;
    return true;
  }
  if (max_iter <= 0) return false;
  // Iterates scaled by the Rayleigh quotient instead of normalised: the quotient and the
  // residual divide by xᵀx.
  const double* start = K + best * k;  // K e_best: the first power step
  for (int i = 0; i < k; ++i) x[i] = start[i];
  for (int it = 1; it <= max_iter; ++it) {
    for (int i = 0; i < k; ++i) y[i] = K[i] * x[0];
    for (int j = 1; j < k; ++j)
      for (int i = 0; i < k; ++i) y[i] += K[j * k + i] * x[j];
    double xy = 0.0, xx = 0.0;
    for (int i = 0; i < k; ++i) xy += x[i] * y[i], xx += x[i] * x[i];
    const double rho = xy / xx;
    const double gap = 2.0 * rho - trace;
    if (gap > 1e-8 * trace) {
      double eta2 = 0.0;
      for (int i = 0; i < k; ++i) eta2 += (y[i] - rho * x[i]) * (y[i] - rho * x[i]);
      if (eta2 <= tol * rho * gap * xx) {
        theta = rho;
        return true;
      }
    }
    // Next iterate y / ρ: its norm stays that of x (no square root on the dependent path).
    const double inv = xx / xy;
    for (int i = 0; i < k; ++i) y[i] *= inv;
    std::swap(x, y);
  }
  return false;
}

// Rinv (k x k, packed column-major, zero below the diagonal) = R⁻¹ for the upper triangle of
// R (leading dimension ldr, nonzero diagonal); dinv: scratch of k.
template <int kN>
void upper_triangular_inverse(const double* __restrict R, Eigen::Index ldr, int k_rt,
                              double* __restrict Rinv, double* __restrict dinv) noexcept {
  const int k = kN > 0 ? kN : k_rt;
  for (int i = 0; i < k; ++i) dinv[i] = 1.0 / R[i * ldr + i];  // multiplications on the chain
  for (int j = 0; j < k; ++j) {
    double* cj = Rinv + j * k;
    for (int i = j + 1; i < k; ++i) cj[i] = 0.0;
    cj[j] = dinv[j];
    for (int i = j - 1; i >= 0; --i) {
      double v = 0.0;
      for (int p = i + 1; p <= j; ++p) v += R[p * ldr + i] * cj[p];
      cj[i] = -v * dinv[i];
    }
  }
}

// B = A² for symmetric k x k A (packed), entry by entry as dot products of A's columns, each
// summed in two halves (shorter dependency chains).
template <int kN>
void symmetric_square(const double* __restrict A, int k_rt, double* __restrict B) noexcept {
  const int k = kN > 0 ? kN : k_rt;
  for (int j = 0; j < k; ++j)
    for (int i = j; i < k; ++i) {
      const double* a = A + i * k;
      const double* b = A + j * k;
      double v0 = 0.0, v1 = 0.0;
      int p = 0;
      for (; p + 1 < k; p += 2) v0 += a[p] * b[p], v1 += a[p + 1] * b[p + 1];
      if (p < k) v0 += a[p] * b[p];
      B[j * k + i] = B[i * k + j] = v0 + v1;
    }
}

template <int kN>
bool triangular_sigma_min(const double* __restrict R, Eigen::Index ldr, int k_rt, double floor,
                          double* __restrict work, double& sigma) noexcept {
  const int k = kN > 0 ? kN : k_rt;
  for (int i = 0; i < k; ++i)
    if (!(std::abs(R[i * ldr + i]) > floor)) return false;
  double* Rinv = work;       // R⁻¹, upper, packed
  double* K = work + k * k;  // R⁻¹ R⁻ᵀ
  double* x = work + 2 * k * k;
  double* y = x + k;
  upper_triangular_inverse<kN>(R, ldr, k, Rinv, y);
  // Column j of K = Σ_{p >= j} (column p of R⁻¹) R⁻¹_jp: contiguous, unit-stride updates.
  for (int j = 0; j < k; ++j) {
    double* kj = K + j * k;
    for (int i = 0; i < k; ++i) kj[i] = 0.0;
    for (int p = j; p < k; ++p) {
      const double* cp = Rinv + p * k;
      const double f = cp[j];
      for (int i = 0; i <= p; ++i) kj[i] += cp[i] * f;
    }
  }
  double theta = 0.0;
  if (largest_eigenvalue<kN>(K, k, 1e-14, 0, x, y, theta)) {
    sigma = 1.0 / std::sqrt(theta);
    return true;
  }
  // Power iteration on (K / trace K)⁸: eigenvalues (θᵢ / trace)⁸ <= 1, so the ratios that
  // set its pace are raised to the eighth power and nothing overflows.
  double tr = 0.0;
  for (int i = 0; i < k; ++i) tr += K[i * k + i];
  const double c = 1.0 / tr;
  for (int i = 0; i < k * k; ++i) K[i] *= c;
  double* A = K;
  double* B = Rinv;
  for (int sq = 0; sq < 3; ++sq) {
    symmetric_square<kN>(A, k, B);
    std::swap(A, B);
  }
  if (!largest_eigenvalue<kN>(A, k, 1e-14, 12, x, y, theta)) return false;
  sigma = 1.0 / std::sqrt(tr * std::sqrt(std::sqrt(std::sqrt(theta))));
  return true;
}
}  // namespace detail

// Rinv (packed k x k, zero below the diagonal) = R⁻¹ for the upper triangle of R.
inline void upper_triangular_inverse(const double* R, Eigen::Index ldr, int k, double* Rinv,
                                     double* dinv) noexcept {
  detail::upper_triangular_inverse<0>(R, ldr, k, Rinv, dinv);
}

// Doubles of scratch triangular_sigma_min() needs for a k x k factor.
constexpr Eigen::Index triangular_sigma_min_work(Eigen::Index k) { return 2 * k * k + 2 * k; }

// The smallest singular value of the k x k upper triangle of R (leading dimension ldr) without
// an SVD: σ_min² = 1 / θ, θ the largest eigenvalue of K = R⁻¹ R⁻ᵀ, certified to 1e-14 relative
// (see detail::largest_eigenvalue). False when a pivot is at or below `floor` (σ_min <= min |r_ii|
// is then too) or the bound does not close (the two smallest singular values nearly equal and
// K not nearly diagonal): an SVD must decide those.
inline bool triangular_sigma_min(const double* R, Eigen::Index ldr, int k, double floor,
                                 double* work, double& sigma) noexcept {
  switch (k) {
    case 1: return detail::triangular_sigma_min<1>(R, ldr, k, floor, work, sigma);
    case 2: return detail::triangular_sigma_min<2>(R, ldr, k, floor, work, sigma);
    case 3: return detail::triangular_sigma_min<3>(R, ldr, k, floor, work, sigma);
    case 4: return detail::triangular_sigma_min<4>(R, ldr, k, floor, work, sigma);
    case 5: return detail::triangular_sigma_min<5>(R, ldr, k, floor, work, sigma);
    case 6: return detail::triangular_sigma_min<6>(R, ldr, k, floor, work, sigma);
    case 7: return detail::triangular_sigma_min<7>(R, ldr, k, floor, work, sigma);
    case 8: return detail::triangular_sigma_min<8>(R, ldr, k, floor, work, sigma);
    default: return detail::triangular_sigma_min<0>(R, ldr, k, floor, work, sigma);
  }
}

namespace detail {
template <int kN, bool trans>
bool tikhonov_csne(const double* __restrict R, Eigen::Index ldr, int k_rt, double lambda,
                   const double* __restrict b, double* __restrict x,
                   double* __restrict work) noexcept {
  const int k = kN > 0 ? kN : k_rt;
  double* G = work;          // N = MᵀM + λ²I, then its Cholesky factor (lower), packed
  double* dinv = work + k * k;
  double* y = dinv + k;
  double* s = y + k;
  const double l2 = lambda * lambda;
  auto r = [&](int i, int j) { return R[j * ldr + i]; };
  // M = Rᵀ (trans) or R; (MᵀM)_ij = Σ_p M_pi M_pj over the rows where both are nonzero.
  for (int j = 0; j < k; ++j)
    for (int i = j; i < k; ++i) {
      double v = 0.0;
      if constexpr (trans)
        for (int p = i; p < k; ++p) v += r(i, p) * r(j, p);
      else
        for (int p = 0; p <= j; ++p) v += r(p, i) * r(p, j);
      G[j * k + i] = v + (i == j ? l2 : 0.0);
    }
  // N = G D Gᵀ, G unit lower (no square roots on the dependent path); column j of the strict
  // lower part holds G_ij, the diagonal D_j, and the upper part D_j G_ij for the next columns.
  for (int j = 0; j < k; ++j) {
    double dj = G[j * k + j];
    for (int p = 0; p < j; ++p) dj -= G[p * k + j] * G[j * k + p];
    if (!(dj > 0.0)) return false;
    G[j * k + j] = dj;
    dinv[j] = 1.0 / dj;
    for (int i = j + 1; i < k; ++i) {
      double v = G[j * k + i];
      for (int p = 0; p < j; ++p) v -= G[p * k + i] * G[j * k + p];
      G[i * k + j] = v;            // D_j G_ij
      G[j * k + i] = v * dinv[j];  // G_ij
    }
  }
  // z <- N⁻¹ z.
  auto solve = [&](double* z) {
    for (int i = 0; i < k; ++i) {
      double v = z[i];
      for (int p = 0; p < i; ++p) v -= G[p * k + i] * z[p];
      z[i] = v;
    }
    for (int i = k - 1; i >= 0; --i) {
      double v = z[i] * dinv[i];
      for (int p = i + 1; p < k; ++p) v -= G[i * k + p] * z[p];
      z[i] = v;
    }
  };
  // out = Mᵀ v.
  auto mt = [&](const double* v, double* out) {
    for (int i = 0; i < k; ++i) {
      double a = 0.0;
      if constexpr (trans)
        for (int p = i; p < k; ++p) a += r(i, p) * v[p];
      else
        for (int p = 0; p <= i; ++p) a += r(p, i) * v[p];
      out[i] = a;
    }
  };
  mt(b, x);
  solve(x);
  // One correction from the least-squares residual s = b − M x itself (corrected semi-normal
  // equations): y = Mᵀ s − λ² x, x += N⁻¹ y.
  for (int i = 0; i < k; ++i) {
    double a = b[i];
    if constexpr (trans)
      for (int p = 0; p <= i; ++p) a -= r(p, i) * x[p];
    else
      for (int p = i; p < k; ++p) a -= r(i, p) * x[p];
    s[i] = a;
  }
  mt(s, y);
  for (int i = 0; i < k; ++i) y[i] -= l2 * x[i];
  solve(y);
  for (int i = 0; i < k; ++i) x[i] += y[i];
  return true;
}
}  // namespace detail

// Doubles of scratch tikhonov_csne() needs for a k x k factor.
constexpr Eigen::Index tikhonov_csne_work(Eigen::Index k) { return k * k + 3 * k; }

// x = argmin ‖M x − b‖² + λ² ‖x‖² for M = R or Rᵀ (`trans`), R the k x k upper triangle of R
// (leading dimension ldr), by the corrected semi-normal equations (Björck): Cholesky of
// N = MᵀM + λ²I and one correction step from the residual of the least-squares problem itself,
// which gives the accuracy of an orthogonal method while ε cond(N) << 1 (the caller checks) at
// a fraction of the dependent square roots and divisions of Givens rotations. False if N is
// not numerically positive definite.
inline bool tikhonov_csne(const double* R, Eigen::Index ldr, int k, bool trans, double lambda,
                          const double* b, double* x, double* work) noexcept {
#define ITASC_CSNE_CASE(N)                                                                 \
  case N:                                                                                  \
    return trans ? detail::tikhonov_csne<N, true>(R, ldr, k, lambda, b, x, work)           \
                 : detail::tikhonov_csne<N, false>(R, ldr, k, lambda, b, x, work);
  switch (k) {
    ITASC_CSNE_CASE(1)
    ITASC_CSNE_CASE(2)
    ITASC_CSNE_CASE(3)
    ITASC_CSNE_CASE(4)
    ITASC_CSNE_CASE(5)
    ITASC_CSNE_CASE(6)
    ITASC_CSNE_CASE(7)
    ITASC_CSNE_CASE(8)
    default:
      return trans ? detail::tikhonov_csne<0, true>(R, ldr, k, lambda, b, x, work)
                   : detail::tikhonov_csne<0, false>(R, ldr, k, lambda, b, x, work);
  }
#undef ITASC_CSNE_CASE
}

// The kernels of the HQP active set (Givens and Householder updates of a factor, triangular
// solves, the null-space update) are in hqp_kernels.hpp.

}  // namespace itasc::solver::dense
