// The dense kernels of the solvers (src/solver/dense.hpp, hqp_kernels.hpp) tested directly
// against Eigen's decompositions: seeded random matrices of every size 1..12 (the unrolled sizes
// 1..8 and the run-time path beyond), tall ones, and rank-deficient ones (products of thinner
// factors).
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <numeric>
#include <random>
#include <vector>

#include "dense.hpp"
#include "hqp_kernels.hpp"

namespace itasc::solver {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr int kMaxSize = 12;

MatrixXd random(Eigen::Index rows, Eigen::Index cols, std::mt19937& g) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  MatrixXd m(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j)
    for (Eigen::Index i = 0; i < rows; ++i) m(i, j) = u(g);
  return m;
}

// rows x cols of rank `rank` exactly (up to rounding): a product of two thin random factors.
MatrixXd random_of_rank(Eigen::Index rows, Eigen::Index cols, Eigen::Index rank, std::mt19937& g) {
  return random(rows, rank, g) * random(rank, cols, g);
}

// A lower-triangular factor with a positive diagonal, as the solvers keep them.
MatrixXd random_lower(Eigen::Index k, std::mt19937& g) {
  const MatrixXd a = random(k, k, g);
  const MatrixXd spd = a * a.transpose() + 0.5 * MatrixXd::Identity(k, k);
  return spd.llt().matrixL();
}

double scale(const MatrixXd& a) { return std::max(1.0, a.norm()); }

// Upper triangle of the first c rows of T (R of a QR factorisation stored in place).
MatrixXd upper(const MatrixXd& t, Eigen::Index c) {
  return t.topRows(c).triangularView<Eigen::Upper>();
}

TEST(DenseHouseholderQr, UnpivotedIsEigensHouseholderQr) {
  std::mt19937 g(11);
  for (int c = 1; c <= kMaxSize; ++c) {
    for (int extra : {0, 3}) {
      const int r = c + extra;
      const MatrixXd a = random(r, c, g);
      MatrixXd t = a;
      VectorXd tau(c);
      std::vector<int> perm(static_cast<std::size_t>(c));
      dense::householder_qr(t, tau, perm.data(), false);
      const Eigen::HouseholderQR<MatrixXd> ref(a);
      const MatrixXd r_ref = upper(ref.matrixQR(), c);
      EXPECT_LE((upper(t, c) - r_ref).norm(), 1e-13 * scale(a)) << r << "x" << c;
      for (int j = 0; j < c; ++j) EXPECT_EQ(perm[static_cast<std::size_t>(j)], j);
      // Qᵀ x as Eigen's Q, and Q Qᵀ x = x.
      const VectorXd x = random(r, 1, g);
      VectorXd y = x;
      dense::apply_qt(t, tau, y.data());
      const VectorXd y_ref = ref.householderQ().transpose() * x;
      EXPECT_LE((y - y_ref).norm(), 1e-13 * x.norm()) << r << "x" << c;
      dense::apply_q(t, tau, y.data());
      EXPECT_LE((y - x).norm(), 1e-13 * x.norm());
    }
  }
}

TEST(DenseHouseholderQr, PivotedFactorsAPermutationAndOrdersTheDiagonal) {
  std::mt19937 g(12);
  for (int c = 1; c <= kMaxSize; ++c) {
    for (int rank : {c, std::max(1, c / 2)}) {
      const int r = c + 2;
      const MatrixXd a = rank == c ? random(r, c, g) : random_of_rank(r, c, rank, g);
      MatrixXd t = a;
      VectorXd tau(c);
      std::vector<int> perm(static_cast<std::size_t>(c));
      dense::householder_qr(t, tau, perm.data(), true);
      std::vector<int> sorted = perm;
      std::sort(sorted.begin(), sorted.end());
      std::vector<int> iota(static_cast<std::size_t>(c));
      std::iota(iota.begin(), iota.end(), 0);
      ASSERT_EQ(sorted, iota);
      // A Π = Q R, column by column.
      const MatrixXd rr = upper(t, c);
      for (int j = 0; j < c; ++j) {
        VectorXd col = VectorXd::Zero(r);
        col.head(c) = rr.col(j);
        dense::apply_q(t, tau, col.data());
        EXPECT_LE((col - a.col(perm[static_cast<std::size_t>(j)])).norm(), 1e-13 * scale(a))
            << r << "x" << c << " column " << j;
      }
      // The diagonal non-increasing in magnitude, as Eigen's column-pivoted QR has it; beyond
      // the rank it is rounding.
      const Eigen::ColPivHouseholderQR<MatrixXd> ref(a);
      for (int k = 0; k < c; ++k) {
        if (k > 0) {
          EXPECT_LE(std::abs(rr(k, k)), std::abs(rr(k - 1, k - 1)) * (1 + 1e-12) + 1e-14);
        }
        if (k < rank) {
          EXPECT_NEAR(std::abs(rr(k, k)), std::abs(ref.matrixQR()(k, k)), 1e-12 * scale(a))
              << r << "x" << c << " k " << k;
        } else {
          EXPECT_LE(std::abs(rr(k, k)), 1e-13 * scale(a)) << r << "x" << c << " k " << k;
        }
      }
    }
  }
}

TEST(DenseJacobiSvd, SingularValuesAndVectorsOfEigensSvd) {
  std::mt19937 g(13);
  for (int c = 1; c <= kMaxSize; ++c) {
    for (int extra : {0, 2}) {  // square: the unrolled sizes; tall: the run-time path
      for (int rank : {c, std::max(1, c - 2)}) {
        const int m = c + extra;
        const MatrixXd a = rank == c ? random(m, c, g) : random_of_rank(m, c, rank, g);
        MatrixXd mm = a;
        MatrixXd v(c, c);
        const int sweeps = dense::jacobi_svd(mm, v);
        ASSERT_GT(sweeps, 0) << m << "x" << c;
        // A V = U Σ with orthogonal V; column j of the result is σ_j u_j.
        EXPECT_LE((a * v - mm).norm(), 1e-13 * scale(a));
        EXPECT_LE((v.transpose() * v - MatrixXd::Identity(c, c)).norm(), 1e-13);
        std::vector<double> sigma(static_cast<std::size_t>(c));
        for (int j = 0; j < c; ++j) sigma[static_cast<std::size_t>(j)] = mm.col(j).norm();
        std::sort(sigma.rbegin(), sigma.rend());
        const VectorXd ref = Eigen::JacobiSVD<MatrixXd>(a).singularValues();
        int above = 0;
        for (int j = 0; j < c; ++j) {
          EXPECT_NEAR(sigma[static_cast<std::size_t>(j)], ref[j], 1e-13 * ref[0]) << m << "x" << c;
          above += sigma[static_cast<std::size_t>(j)] > 1e-10 * ref[0] ? 1 : 0;
        }
        EXPECT_EQ(above, rank) << m << "x" << c;
        // The columns of U Σ are orthogonal (what the sweeps stop on).
        const MatrixXd gram = mm.transpose() * mm;
        for (int i = 0; i < c; ++i)
          for (int j = i + 1; j < c; ++j)
            EXPECT_LE(std::abs(gram(i, j)), 1e-13 * ref[0] * ref[0]) << m << "x" << c;
      }
    }
  }
}

TEST(DenseJacobiSvd, ACarriedRowReceivesItsProductWithV) {
  std::mt19937 g(14);
  for (int k = 1; k <= kMaxSize; ++k) {
    const MatrixXd a = random(k, k, g);
    const MatrixXd z = random(1, k, g);
    MatrixXd with_v = a;
    MatrixXd v(k, k);
    ASSERT_GT(dense::jacobi_svd(with_v, v), 0);
    MatrixXd carried(k + 1, k);
    carried << a, z;
    ASSERT_GT(dense::jacobi_svd_carry(carried, k), 0);
    EXPECT_LE((carried.topRows(k) - with_v).norm(), 1e-13 * scale(a)) << k;
    EXPECT_LE((carried.row(k) - z * v).norm(), 1e-13 * scale(a)) << k;
  }
}

TEST(DenseMgsQr, OrthonormalFactorAndTheTriangleOfEigensQr) {
  std::mt19937 g(15);
  for (int r = 1; r <= kMaxSize; ++r) {
    const int n = r + 3;
    const MatrixXd w0 = random(n, r, g);
    MatrixXd w = w0;
    MatrixXd rr(r, r);
    ASSERT_TRUE(dense::mgs_qr(w, rr));
    EXPECT_LE((w * rr - w0).norm(), 1e-13 * scale(w0));
    EXPECT_LE((w.transpose() * w - MatrixXd::Identity(r, r)).norm(), 1e-13);
    // Eigen's R up to the sign of each row (MGS makes the diagonal positive).
    const MatrixXd ref = upper(Eigen::HouseholderQR<MatrixXd>(w0).matrixQR(), r);
    for (int i = 0; i < r; ++i) {
      EXPECT_GT(rr(i, i), 0.0);
      const double s = ref(i, i) < 0 ? -1.0 : 1.0;
      EXPECT_LE((rr.row(i) - s * ref.row(i)).norm(), 1e-12 * scale(w0)) << r << " row " << i;
    }
  }
  // A column that orthogonalisation reduces to exactly zero: refused.
  MatrixXd w = random(5, 3, g);
  w.col(2).setZero();
  MatrixXd rr(3, 3);
  EXPECT_FALSE(dense::mgs_qr(w, rr));
}

TEST(DenseCholesky, EigensLltAndIndefiniteMatricesRefused) {
  std::mt19937 g(16);
  for (int k = 1; k <= kMaxSize; ++k) {
    const MatrixXd a = random(k, k, g);
    const MatrixXd h = a * a.transpose() + 0.1 * MatrixXd::Identity(k, k);
    MatrixXd l = h;
    ASSERT_TRUE(dense::cholesky(l)) << k;
    const MatrixXd ref = h.llt().matrixL();
    EXPECT_LE((MatrixXd(l.triangularView<Eigen::Lower>()) - ref).norm(), 1e-13 * scale(h)) << k;
    // Indefinite: one negative eigenvalue.
    MatrixXd bad = h;
    bad(k - 1, k - 1) = -1.0 - bad.row(k - 1).head(k - 1).squaredNorm();
    EXPECT_FALSE(dense::cholesky(bad)) << k;
  }
}

TEST(DenseTriangular, InverseAndCertifiedSmallestSingularValue) {
  std::mt19937 g(17);
  int certified = 0;
  for (int k = 1; k <= kMaxSize; ++k) {
    for (double diag : {3.0, 0.3}) {  // diagonally dominant (Gershgorin) and not
      MatrixXd r = random(k, k, g).triangularView<Eigen::Upper>();
      for (int i = 0; i < k; ++i) r(i, i) = (i % 2 == 0 ? 1.0 : -1.0) * (diag + 0.1 * i);
      MatrixXd rinv(k, k);
      VectorXd dinv(k);
      dense::upper_triangular_inverse(r.data(), r.outerStride(), k, rinv.data(), dinv.data());
      const MatrixXd ref = r.triangularView<Eigen::Upper>().solve(MatrixXd::Identity(k, k));
      EXPECT_LE((rinv - ref).norm(), 1e-12 * scale(ref)) << k;

      VectorXd work(dense::triangular_sigma_min_work(k));
      double sigma = 0.0;
      const double smin = Eigen::JacobiSVD<MatrixXd>(r).singularValues()[k - 1];
      if (dense::triangular_sigma_min(r.data(), r.outerStride(), k, 1e-12, work.data(), sigma)) {
        ++certified;
        EXPECT_NEAR(sigma, smin, 1e-12 * smin) << k << " diag " << diag;
      }
    }
  }
  EXPECT_GE(certified, kMaxSize);  // the bound closes on most factors; an SVD decides the rest
  // A pivot at or below the floor: the factor is singular as far as the caller cares.
  MatrixXd r = MatrixXd::Identity(4, 4);
  r(2, 2) = 1e-14;
  VectorXd work(dense::triangular_sigma_min_work(4));
  double sigma = 0.0;
  EXPECT_FALSE(
      dense::triangular_sigma_min(r.data(), r.outerStride(), 4, 1e-12, work.data(), sigma));
}

TEST(DenseTikhonov, CorrectedSemiNormalEquationsSolveTheDampedLeastSquares) {
  std::mt19937 g(18);
  for (int k = 1; k <= kMaxSize; ++k) {
    MatrixXd r = random(k, k, g).triangularView<Eigen::Upper>();
    for (int i = 0; i < k; ++i) r(i, i) += i % 2 == 0 ? 2.0 : -2.0;
    const VectorXd b = random(k, 1, g);
    for (bool trans : {false, true}) {
      for (double lambda : {1e-3, 0.1, 1.0}) {
        const MatrixXd m = trans ? MatrixXd(r.transpose()) : r;
        // Reference: the stacked least-squares problem [M; λI] x = [b; 0] by an orthogonal method.
        MatrixXd stacked(2 * k, k);
        stacked << m, lambda * MatrixXd::Identity(k, k);
        VectorXd rhs = VectorXd::Zero(2 * k);
        rhs.head(k) = b;
        const VectorXd ref = stacked.colPivHouseholderQr().solve(rhs);
        VectorXd x(k), work(dense::tikhonov_csne_work(k));
        ASSERT_TRUE(dense::tikhonov_csne(r.data(), r.outerStride(), k, trans, lambda, b.data(),
                                         x.data(), work.data()));
        EXPECT_LE((x - ref).norm(), 1e-12 * std::max(1.0, ref.norm()))
            << k << (trans ? " Rᵀ" : " R") << " λ " << lambda;
      }
    }
  }
}

TEST(HqpKernels, GivensAddRowUpdatesTheFactorAndItsRightHandSide) {
  std::mt19937 g(19);
  for (int k = 1; k <= kMaxSize; ++k) {
    const MatrixXd l0 = random_lower(k, g);
    const VectorXd c0 = random(k, 1, g);
    const VectorXd d0 = random(k, 1, g);
    const double t = 0.7;
    MatrixXd l = l0;
    VectorXd c = c0, d = d0;
    dense::givens_add_row(l, c, d, t);
    const MatrixXd h = l0 * l0.transpose() + d0 * d0.transpose();
    EXPECT_LE((MatrixXd(l.triangularView<Eigen::Lower>()) - MatrixXd(h.llt().matrixL())).norm(),
              1e-13 * scale(h))
        << k;
    EXPECT_LE((l * c - (l0 * c0 + d0 * t)).norm(), 1e-13 * scale(h)) << k;
  }
}

TEST(HqpKernels, HouseholderAddRowsIsTheBlockUpdate) {
  std::mt19937 g(20);
  for (int k = 1; k <= kMaxSize; ++k) {
    for (int mb : {0, 1, 3, 7}) {
      const MatrixXd l0 = random_lower(k, g);
      const VectorXd c0 = random(k, 1, g);
      const MatrixXd b0 = random(std::max(mb, 1), k, g).topRows(mb);
      const VectorXd t0 = random(std::max(mb, 1), 1, g).col(0).head(mb);
      MatrixXd l = l0, b = b0;
      VectorXd c = c0, t = t0;
      dense::householder_add_rows(l.data(), l.outerStride(), k, b.data(), b.outerStride(), mb,
                                  c.data(), t.data());
      const MatrixXd h = l0 * l0.transpose() + b0.transpose() * b0;
      EXPECT_LE((MatrixXd(l.triangularView<Eigen::Lower>()) - MatrixXd(h.llt().matrixL())).norm(),
                1e-13 * scale(h))
          << k << " + " << mb;
      EXPECT_LE((l * c - (l0 * c0 + b0.transpose() * t0)).norm(), 1e-13 * scale(h));
    }
  }
}

TEST(HqpKernels, TriangularSolvesByColumns) {
  std::mt19937 g(21);
  for (int k = 1; k <= kMaxSize; ++k) {
    const MatrixXd l = random_lower(k, g);
    VectorXd inv(k);
    dense::diag_inverse(l.data(), l.outerStride(), k, inv.data());
    for (int lead = 0; lead < k; lead += 3) {  // leading zeros are skipped: unit vectors
      VectorXd x = random(k, 1, g);
      x.head(lead).setZero();
      VectorXd y = x;
      dense::lsolve(l.data(), l.outerStride(), k, inv.data(), y.data());
      EXPECT_LE((y - l.triangularView<Eigen::Lower>().solve(x)).norm(), 1e-13 * scale(y)) << k;
      y = x;
      dense::ltsolve(l.data(), l.outerStride(), k, inv.data(), y.data());
      EXPECT_LE((y - l.transpose().triangularView<Eigen::Upper>().solve(x)).norm(),
                1e-13 * scale(y))
          << k;
    }
    const VectorXd a = random(k, 1, g), b = random(k, 1, g);
    EXPECT_NEAR(dense::dotp(a.data(), b.data(), k), a.dot(b), 1e-14 * k);
  }
}

// F Z_new = 0 for the rows F fixed, Z_new orthonormal and inside span(Z): the null space a
// level leaves to the levels below.
TEST(HqpKernels, NullspaceUpdateKeepsTheNullSpaceOfTheFixedRows) {
  std::mt19937 g(22);
  for (int n = 1; n <= kMaxSize; ++n) {
    for (bool identity : {true, false}) {
      const int r = identity ? n : std::max(1, n - 2);
      MatrixXd z0 = MatrixXd::Identity(n, n);
      if (!identity) {
        z0 = Eigen::HouseholderQR<MatrixXd>(random(n, n, g)).householderQ();
        z0 = z0.leftCols(r).eval();
      }
      for (int mf : {1, std::max(1, r - 1), r + 1}) {
        const int rank_f = std::min({mf, r, std::max(1, mf - 1)});
        const MatrixXd f = random_of_rank(mf, n, std::min(rank_f, n), g);
        MatrixXd t = (f * z0.leftCols(r)).transpose();  // r x mf
        const Eigen::Index expected =
            Eigen::ColPivHouseholderQR<MatrixXd>(t).setThreshold(1e-10).rank();
        MatrixXd z = identity ? MatrixXd::Identity(n, n) : z0;
        VectorXd tau(r);
        MatrixXd qs(r, r), ws(n, r);
        const int rank = dense::nullspace_update(t, z.leftCols(r), identity, 1e-10, tau, qs, ws);
        ASSERT_EQ(rank, expected) << n << " " << r << " " << mf;
        const MatrixXd zn = z.leftCols(r - rank);
        EXPECT_LE((f * zn).norm(), 1e-12 * scale(f)) << n << " " << r << " " << mf;
        EXPECT_LE((zn.transpose() * zn - MatrixXd::Identity(r - rank, r - rank)).norm(), 1e-13);
        EXPECT_LE((z0 * (z0.transpose() * zn) - zn).norm(), 1e-13);
      }
    }
  }
}

}  // namespace
}  // namespace itasc::solver
