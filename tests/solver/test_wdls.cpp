// The problem structure, the joint-bound helper and the WDLS solver against a reference written
// here from the formulas of WdlsSolver (solver.hpp) with dynamic-size Eigen and JacobiSVD.
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <Eigen/SVD>
#include <unsupported/Eigen/MatrixFunctions>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "helpers.hpp"


namespace {

using namespace itasc::solver;
using namespace itasc::solver::test;
using Eigen::MatrixXd;
using Eigen::VectorXd;

// ---- reference: the formulas of solver.hpp, literally, on the active rows ------------------
struct RefLevel {
  MatrixXd A;
  VectorXd ydot, weight;
};

// The n x n formulas in double lose up to 1e-11 through P −= Ap⁺ Ap on rank-deficient levels, so
// the reference runs the same formulas in long double; the solver must agree to 1e-12.
VectorXd reference_wdls(const std::vector<RefLevel>& levels, const VectorXd& wq_d, double bound_max) {
  using T = long double;
  using M = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
  using V = Eigen::Matrix<T, Eigen::Dynamic, 1>;
  const V wq = wq_d.cast<T>();
  const int n = static_cast<int>(wq.size());
  const M Lq_inv = wq.cwiseSqrt().cwiseInverse().asDiagonal();
  M P = M::Identity(n, n);
  V qdot = V::Zero(n);
  const T d = T(1) / T(bound_max);
  for (const RefLevel& l : levels) {
    const int m = static_cast<int>(l.A.rows());
    if (m == 0) continue;
    const M A = l.A.cast<T>();
    const M Ly = l.weight.cast<T>().cwiseSqrt().asDiagonal();
    const M Ap = A * P;
    Eigen::JacobiSVD<M> svd(Ly * Ap * Lq_inv, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const V ydc = l.ydot.cast<T>() - A * qdot;
    const V& S = svd.singularValues();
    const int p = std::min(m, n);
    const T smin = S[p - 1];
    T lambda = 0;
    if (smin <= d / 2)
      lambda = d / 2;
    else if (smin < d)
      lambda = std::sqrt(smin * (d - smin));
    V coef(p);
    for (int i = 0; i < p; ++i) coef[i] = S[i] / (S[i] * S[i] + lambda * lambda);
    qdot += Lq_inv * svd.matrixV().leftCols(p) * coef.asDiagonal() *
            svd.matrixU().leftCols(p).transpose() * Ly * ydc;
    Eigen::JacobiSVD<M> svd2(Ap, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const V& S2 = svd2.singularValues();
    V inv = V::Zero(S2.size());
    for (int i = 0; i < S2.size(); ++i) inv[i] = S2[i] < T(1e-9) ? T(0) : T(1) / S2[i];
    const int p2 = static_cast<int>(S2.size());
    const M pinv = svd2.matrixV().leftCols(p2) * inv.asDiagonal() *
                   svd2.matrixU().leftCols(p2).transpose();
    P -= pinv * Ap;
  }
  return qdot.cast<double>();
}

// WDLS on p agrees with the reference on the levels' active rows to 1e-12.
::testing::AssertionResult solves_like_reference(const ProblemLayout& layout, const Problem& p,
                                                 const std::vector<RefLevel>& ref) {
  WdlsSolver solver(layout);
  VectorXd qdot(p.joints());
  const Status s = solver.solve(p, qdot);
  if (!s.ok()) return ::testing::AssertionFailure() << "solve failed: " << s.reason;
  const VectorXd expected = reference_wdls(ref, p.joint_weight, 5.75);
  const double err = (qdot - expected).lpNorm<Eigen::Infinity>();
  if (err <= 1e-12 * std::max(1.0, expected.norm())) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "error " << err << "\nitasc " << qdot.transpose()
                                       << "\nref   " << expected.transpose();
}

// A random equality-only problem (levels 1-4, some rank-deficient, weights random, some blocks
// inactive or with weight 0) and the matching reference levels (active rows only).
struct RandomCase {
  ProblemLayout layout{1, 1};
  std::unique_ptr<Problem> problem;
  std::vector<RefLevel> ref;
};

RandomCase random_equality_case(std::mt19937& rng, bool uniform_joint_weights, bool allow_off) {
  const int n = uniform_int(rng, 1, 10);
  const int nl = uniform_int(rng, 1, 4);
  RandomCase c;
  c.layout = ProblemLayout(n, nl);
  for (int k = 0; k < nl; ++k) {
    const int nb = uniform_int(rng, 1, 2);
    for (int b = 0; b < nb; ++b)
      c.layout.add_block("L" + std::to_string(k) + "B" + std::to_string(b), k,
                         uniform_int(rng, 1, 5), RowKind::Equality);
  }
  c.problem = std::make_unique<Problem>(c.layout);
  Problem& p = *c.problem;
  for (int j = 0; j < n; ++j)
    p.joint_weight[j] = uniform_joint_weights ? 1.0 : uniform(rng, 0.2, 5.0);
  if (uniform_joint_weights && uniform_int(rng, 0, 1)) p.joint_weight.setConstant(2.5);
  for (int id = 0; id < static_cast<int>(c.layout.blocks().size()); ++id) {
    const RowBlock& b = c.layout.block(id);
    const int rank = uniform_int(rng, 0, 3) == 0 ? uniform_int(rng, 0, b.rows - 1) : b.rows;
    p.A(id) = random_rows(rng, b.rows, n, rank) * uniform(rng, 0.2, 2.0);
    for (int i = 0; i < b.rows; ++i) p.ydot(id)[i] = uniform(rng, -1.0, 1.0);
    if (uniform_int(rng, 0, 1))
      p.weight(id).setConstant(uniform(rng, 0.1, 3.0));
    else
      for (int i = 0; i < b.rows; ++i) p.weight(id)[i] = uniform(rng, 0.1, 3.0);
    if (allow_off && uniform_int(rng, 0, 7) == 0) p.weight(id)[0] = 0.0;
    if (allow_off && uniform_int(rng, 0, 7) == 0) p.set_active(id, false);
  }
  c.ref.resize(static_cast<std::size_t>(nl));
  for (int k = 0; k < nl; ++k) {
    const PriorityLevel& l = p.level(k);
    std::vector<int> on;
    for (int i = 0; i < l.A.rows(); ++i)
      if (l.active[static_cast<std::size_t>(i)]) on.push_back(i);
    RefLevel& r = c.ref[static_cast<std::size_t>(k)];
    r.A.resize(static_cast<int>(on.size()), n);
    r.ydot.resize(static_cast<int>(on.size()));
    r.weight.resize(static_cast<int>(on.size()));
    for (std::size_t a = 0; a < on.size(); ++a) {
      r.A.row(static_cast<int>(a)) = l.A.row(on[a]);
      r.ydot[static_cast<int>(a)] = l.ydot[on[a]];
      r.weight[static_cast<int>(a)] = l.weight[on[a]];
    }
  }
  return c;
}

// ---- problem structure --------------------------------------------------------------------

TEST(ProblemLayout, BlocksGetConsecutiveOffsetsPerLevel) {
  ProblemLayout layout(8, 2);
  const int grip = layout.add_block("pull_drawer_handle", 0, 6, RowKind::Equality);
  const int lim = layout.add_block("elbow_limit", 0, 2, RowKind::Inequality);
  const int post = layout.add_block("keep_joint_config", 1, 8, RowKind::Equality);
  EXPECT_EQ(layout.block(grip).offset, 0);
  EXPECT_EQ(layout.block(lim).offset, 6);
  EXPECT_EQ(layout.block(post).offset, 0);
  EXPECT_EQ(layout.rows(0), 8);
  EXPECT_EQ(layout.rows(1), 8);
  EXPECT_EQ(layout.total_rows(), 16);
  EXPECT_EQ(layout.max_rows(), 8);
  EXPECT_EQ(layout.find("elbow_limit"), lim);
  EXPECT_FALSE(layout.find("nope").has_value());
}

TEST(ProblemLayout, SetupErrorsSayExpectedAndGot) {
  ProblemLayout layout(3, 2);
  try {
    layout.add_block("t", 2, 1, RowKind::Equality);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "ProblemLayout::add_block(\"t\"): expected a level in [0, 1], got 2");
  }
  try {
    layout.add_block("t", 0, 0, RowKind::Equality);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "ProblemLayout::add_block(\"t\"): expected at least 1 row, got 0");
  }
  layout.add_block("t", 0, 1, RowKind::Equality);
  EXPECT_THROW(layout.add_block("t", 1, 1, RowKind::Equality), std::invalid_argument);
  EXPECT_THROW(ProblemLayout(0, 1), std::invalid_argument);
}

TEST(Problem, BlockViewsWriteInPlaceAndFlagsMirrorRows) {
  ProblemLayout layout(3, 1);
  layout.add_block("a", 0, 2, RowKind::Equality);
  const int b = layout.add_block("b", 0, 1, RowKind::Inequality);
  Problem p(layout);
  EXPECT_EQ(p.level(0).kind[2], RowKind::Inequality);
  EXPECT_TRUE(std::isinf(p.level(0).upper[2]));
  EXPECT_EQ(p.level(0).weight, VectorXd::Ones(3));
  p.A(b) << 1, 2, 3;
  p.upper(b)[0] = 0.5;
  EXPECT_EQ(p.level(0).A.row(2), Eigen::RowVector3d(1, 2, 3));
  EXPECT_EQ(p.level(0).upper[2], 0.5);
  p.set_active(b, false);
  EXPECT_FALSE(p.active(b));
  EXPECT_EQ(p.level(0).active[2], 0);
  EXPECT_EQ(p.level(0).active[0], 1);
}

TEST(JointBounds, IntersectVelocityAndPositionLimits) {
  ProblemLayout layout(4, 1);
  layout.add_block("t", 0, 1, RowKind::Equality);
  Problem p(layout);
  JointLimits lim;
  lim.q_min = VectorXd::Constant(4, -1.0);
  lim.q_max = VectorXd::Constant(4, 1.0);
  lim.q_max[3] = std::numeric_limits<double>::infinity();
  lim.qdot_max = VectorXd::Constant(4, 2.0);
  lim.margin = 0.1;
  lim.gain = 0.5;
  const double dt = 0.01;
  VectorXd q(4);
  q << 0.0, 0.895, 1.2, 0.0;  // middle, near the upper limit, beyond it, unbounded above
  ASSERT_TRUE(set_joint_bounds(p, q, lim, dt).ok());
  EXPECT_DOUBLE_EQ(p.qdot_min[0], -2.0);
  EXPECT_DOUBLE_EQ(p.qdot_max[0], 2.0);
  EXPECT_NEAR(p.qdot_max[1], 0.5 * (1.0 - 0.1 - 0.895) / dt, 1e-12);  // 0.25 rad/s
  EXPECT_DOUBLE_EQ(p.qdot_min[1], -2.0);
  // Beyond the upper limit: must move back, at most at the velocity limit.
  EXPECT_DOUBLE_EQ(p.qdot_max[2], -2.0);
  EXPECT_DOUBLE_EQ(p.qdot_min[2], -2.0);
  EXPECT_DOUBLE_EQ(p.qdot_max[3], 2.0);
  // Margins that overlap never give lower > upper.
  lim.margin = 1.5;
  ASSERT_TRUE(set_joint_bounds(p, q, lim, dt).ok());
  for (int j = 0; j < 4; ++j) EXPECT_LE(p.qdot_min[j], p.qdot_max[j]);
  Status s = set_joint_bounds(p, q, lim, 0.0);
  EXPECT_EQ(s.code, StatusCode::InvalidInput);
  EXPECT_EQ(s.reason, "set_joint_bounds: dt must be > 0");
  lim.qdot_max.resize(3);
  EXPECT_EQ(set_joint_bounds(p, q, lim, dt).code, StatusCode::InvalidInput);
}

// ---- WDLS -----------------------------------------------------------------------------------

TEST(Wdls, MatchesReferenceOnRandomProblemsIncludingRankDeficient) {
  std::mt19937 rng(20130611);
  int rank_deficient = 0;
  for (int trial = 0; trial < 600; ++trial) {
    RandomCase c = random_equality_case(rng, trial % 3 == 0, true);
    WdlsSolver solver(c.layout);
    VectorXd qdot(c.layout.joints());
    const Status s = solver.solve(*c.problem, qdot);
    ASSERT_TRUE(s.ok()) << s.reason;
    const VectorXd ref = reference_wdls(c.ref, c.problem->joint_weight, 5.75);
    ASSERT_LE((qdot - ref).lpNorm<Eigen::Infinity>(), 1e-12 * std::max(1.0, ref.norm()))
        << "trial " << trial << "\nitasc " << qdot.transpose() << "\nref   " << ref.transpose();
    for (const RefLevel& l : c.ref) {
      if (l.A.rows() == 0) continue;
      Eigen::JacobiSVD<MatrixXd> svd(l.A);
      if (svd.singularValues().minCoeff() < 1e-9 && l.A.rows() <= l.A.cols()) ++rank_deficient;
    }
  }
  EXPECT_GT(rank_deficient, 100);  // the random cases do exercise the damping and the threshold
}

TEST(Wdls, MatchesReferenceForOtherBoundMax) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    RandomCase c = random_equality_case(rng, false, false);
    const double bound_max = uniform(rng, 0.5, 50.0);
    WdlsSolver solver(c.layout, WdlsOptions{bound_max});
    VectorXd qdot(c.layout.joints());
    ASSERT_TRUE(solver.solve(*c.problem, qdot).ok());
    const VectorXd ref = reference_wdls(c.ref, c.problem->joint_weight, bound_max);
    ASSERT_LE((qdot - ref).lpNorm<Eigen::Infinity>(), 1e-12 * std::max(1.0, ref.norm()))
        << "trial " << trial << " bound_max " << bound_max;
  }
}

// Joints that a level's rows do not move (zero columns: the other arm, the head) keep their unit
// directions in the null space without the reflectors being applied; the result must not change.
TEST(Wdls, JointsALevelDoesNotMoveMatchReference) {
  std::mt19937 rng(4242);
  int with_zero_columns = 0;
  for (int trial = 0; trial < 400; ++trial) {
    RandomCase c = random_equality_case(rng, trial % 2 == 0, false);
    Problem& p = *c.problem;
    const int n = p.joints();
    if (n < 3 || p.levels() < 2) continue;
    for (int j = 0; j < n; ++j) {
      if (uniform_int(rng, 0, 2) != 0) continue;
      for (int id = 0; id < static_cast<int>(c.layout.blocks().size()); ++id)
        if (c.layout.block(id).level == 0) p.A(id).col(j).setZero();
      c.ref[0].A.col(j).setZero();
      ++with_zero_columns;
    }
    WdlsSolver solver(c.layout);
    VectorXd qdot(n);
    ASSERT_TRUE(solver.solve(p, qdot).ok());
    const VectorXd ref = reference_wdls(c.ref, p.joint_weight, 5.75);
    ASSERT_LE((qdot - ref).lpNorm<Eigen::Infinity>(), 1e-12 * std::max(1.0, ref.norm()))
        << "trial " << trial << "\nitasc " << qdot.transpose() << "\nref   " << ref.transpose();
  }
  EXPECT_GT(with_zero_columns, 200);
}

// A posture-like level (A = a I on every joint, one weight) has its own exact shortcut in the
// solver, and a diagonal one (per-joint gains) a cheaper A Z; both must give the reference's
// numbers wherever they sit in the hierarchy, with and without damping (|a| around 1/bound_max).
TEST(Wdls, ScaledIdentityLevelMatchesReference) {
  std::mt19937 rng(1107);
  int shortcut_levels = 0, diagonal_levels = 0, untouched_joints = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int n = uniform_int(rng, 1, 9);
    const int nl = uniform_int(rng, 1, 4);
    const int at = uniform_int(rng, 0, nl - 1);  // the level that is a I
    ProblemLayout layout(n, nl);
    std::vector<int> blocks;
    for (int k = 0; k < nl; ++k)
      blocks.push_back(layout.add_block("L" + std::to_string(k), k, k == at ? n : uniform_int(rng, 1, 5),
                                        RowKind::Equality));
    Problem p(layout);
    if (uniform_int(rng, 0, 1)) p.joint_weight.setConstant(uniform(rng, 0.3, 3.0));
    std::vector<RefLevel> ref(static_cast<std::size_t>(nl));
    for (int k = 0; k < nl; ++k) {
      const RowBlock& b = layout.block(blocks[static_cast<std::size_t>(k)]);
      if (k == at) {
        const double a = uniform_int(rng, 0, 2) == 0 ? uniform(rng, 0.05, 0.25) : uniform(rng, -2.0, 2.0);
        p.A(blocks[static_cast<std::size_t>(k)]) = a * MatrixXd::Identity(n, n);
        if (uniform_int(rng, 0, 2) == 0) {  // per-joint gains (a weighted posture): diagonal
          for (int j = 1; j < n; ++j) p.A(blocks[static_cast<std::size_t>(k)])(j, j) = uniform(rng, 0.03, 2.0);
          ++diagonal_levels;
        }
        p.weight(blocks[static_cast<std::size_t>(k)]).setConstant(uniform(rng, 0.1, 2.0));
      } else {
        const int rank = uniform_int(rng, 0, 3) == 0 ? uniform_int(rng, 0, b.rows - 1) : b.rows;
        p.A(blocks[static_cast<std::size_t>(k)]) = random_rows(rng, b.rows, n, rank);
        for (int i = 0; i < b.rows; ++i) p.weight(blocks[static_cast<std::size_t>(k)])[i] = uniform(rng, 0.1, 3.0);
      }
      for (int i = 0; i < b.rows; ++i) p.ydot(blocks[static_cast<std::size_t>(k)])[i] = uniform(rng, -1.0, 1.0);
      RefLevel& r = ref[static_cast<std::size_t>(k)];
      r.A = p.A(blocks[static_cast<std::size_t>(k)]);
      r.ydot = p.ydot(blocks[static_cast<std::size_t>(k)]);
      r.weight = p.weight(blocks[static_cast<std::size_t>(k)]);
    }
    if (p.joint_weight.isConstant(p.joint_weight[0])) ++shortcut_levels;
    // Joints the levels above do not move (the other arm): unit directions of the null space,
    // which a diagonal last level decouples from the rest.
    if (at == nl - 1 && at > 0 && uniform_int(rng, 0, 1) == 0) {
      for (int j = 0; j < n; ++j) {
        if (uniform_int(rng, 0, 1) == 0) continue;
        for (int k = 0; k < at; ++k) {
          p.A(blocks[static_cast<std::size_t>(k)]).col(j).setZero();
          ref[static_cast<std::size_t>(k)].A.col(j).setZero();
        }
      }
      ++untouched_joints;
    }
    ASSERT_TRUE(solves_like_reference(layout, p, ref)) << "trial " << trial;
  }
  EXPECT_GT(shortcut_levels, 100);  // uniform joint weights: the shortcut's condition
  EXPECT_GT(diagonal_levels, 80);
  EXPECT_GT(untouched_joints, 40);
}

// Levels with chosen singular values around the damping zone (d/2 < σ_min < d, where λ depends
// on σ_min), wide and tall, well separated or with the two smallest nearly equal: a full-rank
// level whose σ_min its triangular factor certifies is solved without Jacobi sweeps (the report
// counts none), the others with them; both must give the reference's numbers and σ_min.
TEST(Wdls, DampingZoneLevelsMatchReferenceWithAndWithoutSweeps) {
  std::mt19937 rng(5750);
  const double d = 1.0 / 5.75;
  int without_sweeps = 0, with_sweeps = 0, tall = 0;
  for (int trial = 0; trial < 600; ++trial) {
    const int n = uniform_int(rng, 2, 10);
    const int m = uniform_int(rng, 1, trial % 4 == 0 ? n + 3 : n);
    const int p = std::min(m, n);
    VectorXd sv(p);
    for (int i = 0; i < p; ++i) sv[i] = uniform(rng, 0.3, 4.0);
    sv[p - 1] = uniform(rng, 0.3 * d, 1.3 * d);
    if (p > 1 && uniform_int(rng, 0, 3) == 0) sv[p - 2] = sv[p - 1] * (1.0 + 1e-6 * uniform(rng, 0.0, 1.0));
    const MatrixXd U = random_orthogonal(rng, m), V = random_orthogonal(rng, n);
    ProblemLayout layout(n, 2);
    const int task = layout.add_block("task", 0, m, RowKind::Equality);
    const int post = layout.add_block("posture", 1, n, RowKind::Equality);
    Problem pr(layout);
    pr.A(task) = U.leftCols(p) * sv.asDiagonal() * V.leftCols(p).transpose();
    for (int i = 0; i < m; ++i) pr.ydot(task)[i] = uniform(rng, -1.0, 1.0);
    pr.A(post).setIdentity();
    for (int i = 0; i < n; ++i) pr.ydot(post)[i] = uniform(rng, -1.0, 1.0);
    pr.weight(post).setConstant(0.1);
    std::vector<RefLevel> ref{{pr.A(task), pr.ydot(task), pr.weight(task)},
                              {pr.A(post), pr.ydot(post), pr.weight(post)}};
    WdlsSolver solver(layout);
    VectorXd qdot(n);
    ASSERT_TRUE(solver.solve(pr, qdot).ok());
    const VectorXd expected = reference_wdls(ref, pr.joint_weight, 5.75);
    ASSERT_LE((qdot - expected).lpNorm<Eigen::Infinity>(), 1e-12 * std::max(1.0, expected.norm()))
        << "trial " << trial << " m " << m << " n " << n << " sv " << sv.transpose();
    const LevelReport& l0 = solver.report().levels[0];
    EXPECT_NEAR(l0.sigma_min, m <= n ? sv[p - 1] : sv.minCoeff(), 1e-13) << "trial " << trial;
    (solver.report().iterations == 0 ? without_sweeps : with_sweeps)++;
    if (m > n) ++tall;
  }
  EXPECT_GT(without_sweeps, 300);
  EXPECT_GT(with_sweeps, 50);
  EXPECT_GT(tall, 50);
}

// Levels as the engine builds them: every level holds a block of every task (most switched
// off), a task that leaves joints untouched (the other arm), joint-limit rows (one joint each,
// a few active) and a posture with per-joint gains (joint weights as a change of variables),
// its rows in any order. The joint-space levels take the solver's shortcuts (the a I closed
// form, A Z from the selected rows of Z, the decoupled last level); all must give the
// reference's numbers on the active rows.
TEST(Wdls, JointSpaceLevelsAsTheEngineBuildsThemMatchReference) {
  std::mt19937 rng(1017);
  for (int trial = 0; trial < 400; ++trial) {
    const int n = uniform_int(rng, 2, 12);
    const int mt = uniform_int(rng, 1, std::min(6, n));
    ProblemLayout layout(n, 3);
    std::vector<int> task(3), post(3);
    std::vector<std::vector<int>> limit(3);
    for (int k = 0; k < 3; ++k) {
      task[static_cast<std::size_t>(k)] = layout.add_block("task" + std::to_string(k), k, mt, RowKind::Equality);
      for (int j = 0; j < n; ++j)
        limit[static_cast<std::size_t>(k)].push_back(
            layout.add_block("limit" + std::to_string(k) + "_" + std::to_string(j), k, 1, RowKind::Equality));
      post[static_cast<std::size_t>(k)] = layout.add_block("post" + std::to_string(k), k, n, RowKind::Equality);
    }
    Problem p(layout);
    for (int id = 0; id < static_cast<int>(layout.blocks().size()); ++id) {
      p.A(id).setConstant(0.5);  // switched-off blocks hold stale values
      p.set_active(id, false);
    }
    VectorXd gain(n);
    for (int j = 0; j < n; ++j) gain[j] = uniform_int(rng, 0, 3) == 0 ? uniform(rng, 0.02, 0.5) : 1.0;
    const bool uniform_post = uniform_int(rng, 0, 3) == 0;
    if (uniform_post) gain.setConstant(gain[0]);
    // The levels' order: task, limits, posture (the drawer's), or limits first.
    const int lt = uniform_int(rng, 0, 2) == 0 ? 1 : 0, ll = 1 - lt, lp = 2;
    MatrixXd At = random_rows(rng, mt, n, mt);
    for (int j = 0; j < n; ++j)
      if (uniform_int(rng, 0, 2) == 0) At.col(j).setZero();  // joints the task does not move
    p.A(task[lt]) = At;
    p.set_active(task[lt], true);
    for (int i = 0; i < mt; ++i) p.ydot(task[lt])[i] = uniform(rng, -1.0, 1.0);
    std::vector<RefLevel> ref(3);
    ref[static_cast<std::size_t>(lt)] = {At, p.ydot(task[lt]), p.weight(task[lt])};
    MatrixXd Al(0, n);
    VectorXd yl(0), wl(0);
    for (int j = 0; j < n; ++j) {
      if (uniform_int(rng, 0, 3) != 0) continue;
      const int b = limit[static_cast<std::size_t>(ll)][static_cast<std::size_t>(j)];
      p.A(b).setZero();
      p.A(b)(0, j) = gain[j];
      p.ydot(b)[0] = uniform(rng, -1.0, 1.0);
      p.weight(b)[0] = uniform(rng, 0.1, 1.0);
      p.set_active(b, true);
      Al.conservativeResize(Al.rows() + 1, n);
      Al.row(Al.rows() - 1) = p.A(b).row(0);
      yl.conservativeResize(yl.size() + 1);
      yl[yl.size() - 1] = p.ydot(b)[0];
      wl.conservativeResize(wl.size() + 1);
      wl[wl.size() - 1] = p.weight(b)[0];
    }
    ref[static_cast<std::size_t>(ll)] = {Al, yl, wl};
    std::vector<int> order(static_cast<std::size_t>(n));
    for (int j = 0; j < n; ++j) order[static_cast<std::size_t>(j)] = j;
    if (uniform_int(rng, 0, 1)) std::shuffle(order.begin(), order.end(), rng);
    auto Ap = p.A(post[lp]);
    Ap.setZero();
    for (int i = 0; i < n; ++i) Ap(i, order[static_cast<std::size_t>(i)]) = gain[order[static_cast<std::size_t>(i)]];
    for (int i = 0; i < n; ++i) p.ydot(post[lp])[i] = uniform(rng, -1.0, 1.0);
    p.weight(post[lp]).setConstant(uniform(rng, 0.01, 1.0));
    p.set_active(post[lp], true);
    ref[static_cast<std::size_t>(lp)] = {Ap, p.ydot(post[lp]), p.weight(post[lp])};
    ASSERT_TRUE(solves_like_reference(layout, p, ref)) << "trial " << trial;
  }
}

// A 6-row task driven through a singularity and out again, σ_min sweeping 0.4 -> 0 -> 0.4 across
// both damping boundaries (d and d/2) while the singular directions turn: at every step the
// solver matches the reference (whichever path it takes: certified factor, sweeps near the
// singularity), the task's q̇ stays within bound_max ‖ẏ‖, and q̇ changes continuously (the
// damping rule is continuous in σ_min: no jump where the solver switches paths) except where
// the rank itself changes.
TEST(Wdls, PassingThroughASingularityIsSmoothBoundedAndMatchesReference) {
  std::mt19937 rng(2718);
  const int n = 7, m = 6;
  ProblemLayout layout(n, 2);
  const int task = layout.add_block("task", 0, m, RowKind::Equality);
  const int post = layout.add_block("posture", 1, n, RowKind::Equality);
  Problem p(layout);
  const MatrixXd U = random_orthogonal(rng, m), V0 = random_orthogonal(rng, n);
  MatrixXd Wg = MatrixXd::Zero(n, n);  // a skew generator: V turns as the arm moves
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < j; ++i) Wg(i, j) = uniform(rng, -0.5, 0.5), Wg(j, i) = -Wg(i, j);
  VectorXd sv(m);
  sv << 2.0, 1.4, 1.0, 0.7, 0.5, 0.4;
  for (int i = 0; i < m; ++i) p.ydot(task)[i] = uniform(rng, -1.0, 1.0);
  p.A(post).setIdentity();
  for (int i = 0; i < n; ++i) p.ydot(post)[i] = uniform(rng, -1.0, 1.0);
  p.weight(post).setConstant(0.1);
  WdlsSolver solver(layout);
  VectorXd qdot(n), prev(n);
  const int steps = 2000;
  double largest_step = 0.0, prev_sigma = 1.0;
  int with_sweeps = 0, rank_change_steps = 0;
  for (int k = 0; k <= steps; ++k) {
    const double s = static_cast<double>(k) / steps;  // σ_min = 0.4 |1 − 2 s|
    sv[m - 1] = 0.4 * std::abs(1.0 - 2.0 * s);
    const MatrixXd V = (V0 * (s * Wg).exp()).leftCols(m);
    p.A(task) = U * sv.asDiagonal() * V.transpose();
    ASSERT_TRUE(solver.solve(p, qdot).ok()) << "step " << k;
    std::vector<RefLevel> ref{{p.A(task), p.ydot(task), p.weight(task)},
                              {p.A(post), p.ydot(post), p.weight(post)}};
    const VectorXd expected = reference_wdls(ref, p.joint_weight, 5.75);
    ASSERT_LE((qdot - expected).lpNorm<Eigen::Infinity>(), 1e-12 * std::max(1.0, expected.norm()))
        << "step " << k << " sigma_min " << sv[m - 1];
    const VectorXd task_part = solver.report().levels[0].qdot;
    ASSERT_LE(task_part.norm(), 5.75 * p.ydot(task).norm() + 1e-12) << "step " << k;
    // Where the task's rank changes (σ_min at or below pinv_threshold on one side), the original
    // algorithm's undamped projector P gains or loses a direction for the posture: a jump there
    // is the formula's, not the solver's.
    const bool rank_changes = std::min(sv[m - 1], prev_sigma) <= 1e-9;
    if (k > 0 && !rank_changes) largest_step = std::max(largest_step, (qdot - prev).norm());
    if (k > 0 && rank_changes) ++rank_change_steps;
    prev = qdot;
    prev_sigma = sv[m - 1];
    with_sweeps += solver.report().iterations > 0 ? 1 : 0;
  }
  // Steps of 4e-4 in σ_min and in the rotation: a continuous q̇ moves by little per step (a jump
  // of the damping or of the null space would be of order ‖q̇‖).
  EXPECT_LT(largest_step, 0.05);
  EXPECT_EQ(rank_change_steps, 2);  // into and out of the exact singularity
  EXPECT_GT(with_sweeps, 0);            // the fallback took the steps around σ_min = 0
  EXPECT_LT(with_sweeps, steps / 2);    // the factor certified the rest
}

// A lower level never changes what a higher level achieves beyond the 1e-9 threshold of the
// null-space projector (uniform joint weights: with others the formula's P is not Wq-orthogonal).
TEST(Wdls, LowerLevelsDoNotChangeHigherOnes) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 300; ++trial) {
    RandomCase c = random_equality_case(rng, true, false);
    Problem& p = *c.problem;
    if (p.levels() < 2) continue;
    WdlsSolver solver(c.layout);
    VectorXd full(p.joints()), upto(p.joints());
    ASSERT_TRUE(solver.solve(p, full).ok());
    const int keep = uniform_int(rng, 0, p.levels() - 2);
    for (int id = 0; id < static_cast<int>(c.layout.blocks().size()); ++id)
      if (c.layout.block(id).level > keep) p.set_active(id, false);
    ASSERT_TRUE(solver.solve(p, upto).ok());
    for (int k = 0; k <= keep; ++k) {
      const MatrixXd& A = p.level(k).A;
      EXPECT_LE((A * full - A * upto).lpNorm<Eigen::Infinity>(), 1e-8 * (1.0 + upto.norm()))
          << "trial " << trial << " level " << k;
    }
  }
}

// Per level ‖Lq Δq̇‖ <= bound_max ‖Ly ẏc‖: what bound_max means, also at singularities.
TEST(Wdls, VelocityBoundedBySingularityDamping) {
  ProblemLayout layout(3, 1);
  const int t = layout.add_block("t", 0, 2, RowKind::Equality);
  Problem p(layout);
  WdlsSolver solver(layout);
  VectorXd qdot(3);
  for (double eps : {1e-1, 1e-3, 1e-6, 1e-12, 0.0}) {
    p.A(t) << 1, 0, 0, 0, eps, 0;  // second row degenerates
    p.ydot(t) << 0.0, 1.0;
    ASSERT_TRUE(solver.solve(p, qdot).ok());
    EXPECT_LE(qdot.norm(), 5.75 * 1.0 + 1e-12) << eps;
    const double d = 1.0 / 5.75;
    EXPECT_DOUBLE_EQ(solver.report().levels[0].sigma_min, eps);
    EXPECT_DOUBLE_EQ(solver.report().levels[0].damping,
                     eps <= d / 2 ? d / 2 : (eps < d ? std::sqrt(eps * (d - eps)) : 0.0));
  }
  p.A(t) << 1, 0, 0, 0, 1, 0;  // regular: exact solution, no damping
  ASSERT_TRUE(solver.solve(p, qdot).ok());
  EXPECT_NEAR(qdot[1], 1.0, 1e-15);
  EXPECT_EQ(solver.report().levels[0].damping, 0.0);
}

TEST(Wdls, InequalityRowsAreReportedNotSupported) {
  ProblemLayout layout(3, 2);
  layout.add_block("task", 0, 2, RowKind::Equality);
  const int lim = layout.add_block("limit", 1, 1, RowKind::Inequality);
  Problem p(layout);
  WdlsSolver solver(layout);
  VectorXd qdot = VectorXd::Ones(3);
  Status s = solver.solve(p, qdot);
  EXPECT_EQ(s.code, StatusCode::NotSupported);
  EXPECT_EQ(s.level, 1);
  EXPECT_EQ(s.reason,
            "iTaSC::WDLSPriorVelSolver handles equality rows only; this level has active inequality "
            "rows (use itasc::HQPVelSolver, or switch their block off)");
  EXPECT_EQ(qdot, VectorXd::Zero(3));
  p.set_active(lim, false);
  EXPECT_TRUE(solver.solve(p, qdot).ok());
}

TEST(Wdls, InvalidInputIsAStatus) {
  ProblemLayout layout(2, 1);
  const int t = layout.add_block("task", 0, 1, RowKind::Equality);
  Problem p(layout);
  WdlsSolver solver(layout);
  VectorXd qdot(2);
  p.joint_weight[1] = 0.0;
  EXPECT_EQ(solver.solve(p, qdot).code, StatusCode::InvalidInput);
  EXPECT_EQ(solver.solve(p, qdot).reason, "every joint weight must be finite and > 0");
  p.joint_weight[1] = 1.0;
  p.weight(t)[0] = -1.0;
  EXPECT_EQ(solver.solve(p, qdot).code, StatusCode::InvalidInput);
  p.weight(t)[0] = 1.0;
  VectorXd wrong(3);
  EXPECT_EQ(solver.solve(p, wrong).reason, "qdot must have one entry per joint");
  EXPECT_EQ(to_string(StatusCode::InfeasibleAtLevel), "infeasible at level");
}

TEST(Wdls, ReportsResidualsAndFreedom) {
  ProblemLayout layout(3, 2);
  const int a = layout.add_block("a", 0, 2, RowKind::Equality);
  const int b = layout.add_block("b", 1, 3, RowKind::Equality);
  Problem p(layout);
  p.A(a) << 1, 0, 0, 0, 1, 0;
  p.ydot(a) << 0.1, 0.2;
  p.A(b).setIdentity();
  p.ydot(b) << 1, 1, 1;
  WdlsSolver solver(layout);
  VectorXd qdot(3);
  ASSERT_TRUE(solver.solve(p, qdot).ok());
  const Report& r = solver.report();
  EXPECT_NEAR(qdot[0], 0.1, 1e-15);
  EXPECT_NEAR(qdot[1], 0.2, 1e-15);
  // Ly A P Lq⁻¹ of the posture level has singular values (1, 0, 0): σ_min = 0, so the rule damps
  // it with λ = d / 2 (as the original iTaSC does).
  const double lambda = 0.5 / 5.75;
  EXPECT_EQ(r.levels[1].damping, lambda);
  EXPECT_NEAR(qdot[2], 1.0 / (1.0 + lambda * lambda), 1e-15);
  EXPECT_EQ(r.levels[0].dof_available, 3);
  EXPECT_EQ(r.levels[1].dof_available, 1);
  EXPECT_NEAR(r.levels[0].residual_norm, 0.0, 1e-15);
  // The posture level is sacrificed on the two joints the task owns.
  EXPECT_NEAR(r.levels[1].residual_norm, std::hypot(0.9, 0.8, 1.0 - qdot[2]), 1e-14);
  EXPECT_NEAR(r.levels[1].residual_norm_before, std::hypot(0.9, 0.8, 1.0), 1e-14);
  EXPECT_NEAR(r.levels[1].residual[0], -0.9, 1e-15);
  EXPECT_EQ(r.levels[1].state[0], RowState::Equality);
}

TEST(Wdls, SolveAllocatesNothing) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    RandomCase c = random_equality_case(rng, trial % 2 == 0, true);
    WdlsSolver solver(c.layout);
    VectorXd qdot(c.layout.joints());
    ASSERT_TRUE(solver.solve(*c.problem, qdot).ok()) << "trial " << trial;
    c.problem->level(0).A *= 0.5;
    bool ok = false;
    const std::size_t n = allocations_during([&] { ok = solver.solve(*c.problem, qdot).ok(); });
    EXPECT_EQ(n, 0u) << "trial " << trial;
    EXPECT_TRUE(ok) << "trial " << trial;
  }
}

// H = J_f⁺ of the VKCs: full column rank takes a QR, the rest an SVD; both must agree with the
// thresholded pseudo-inverse from Eigen's JacobiSVD.
TEST(Solvers, PseudoInverseMatchesEigenSvdAtAndAwayFromFullRank) {
  std::mt19937 rng(61);
  const double threshold = 1e-6;
  int full = 0, deficient = 0;
  for (int trial = 0; trial < 800; ++trial) {
    const int c = uniform_int(rng, 1, kPinvMaxCols);
    const int r = uniform_int(rng, 1, 12);
    const int p = std::min(r, c);
    const int rank = uniform_int(rng, 0, 3) == 0 ? uniform_int(rng, 0, p - 1) : p;
    MatrixXd M = random_rows(rng, r, c, rank) * uniform(rng, 0.1, 3.0);
    if (rank == p && uniform_int(rng, 0, 3) == 0) {  // one small singular value, kept
      Eigen::JacobiSVD<MatrixXd> s(M, Eigen::ComputeThinU | Eigen::ComputeThinV);
      VectorXd sv = s.singularValues();
      sv[p - 1] = 1e2 * threshold * uniform(rng, 1.0, 10.0);
      M = s.matrixU() * sv.asDiagonal() * s.matrixV().transpose();
    }
    // Reference in long double; a double computation errs by about ε κ ‖M⁺‖ (κ of the kept
    // part), so the tolerance grows with κ.
    using ML = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
    Eigen::JacobiSVD<ML> svd(M.cast<long double>(), Eigen::ComputeThinU | Eigen::ComputeThinV);
    Eigen::Matrix<long double, Eigen::Dynamic, 1> inv = Eigen::Matrix<long double, Eigen::Dynamic, 1>::Zero(p);
    double kappa = 1.0;
    for (int i = 0; i < p; ++i)
      if (svd.singularValues()[i] > threshold) {
        inv[i] = 1.0L / svd.singularValues()[i];
        kappa = static_cast<double>(svd.singularValues()[0] / svd.singularValues()[i]);
      }
    const MatrixXd expected =
        (svd.matrixV() * inv.asDiagonal() * svd.matrixU().transpose()).cast<double>();
    MatrixXd H(c, r);
    ASSERT_TRUE(pseudo_inverse(M, threshold, H)) << "trial " << trial;
    ASSERT_LE((H - expected).lpNorm<Eigen::Infinity>(),
              1e-12 * std::max(1.0, kappa / 100.0) * std::max(1.0, expected.norm()))
        << "trial " << trial << " r " << r << " c " << c << " rank " << rank << " kappa " << kappa;
    (rank == p && r >= c ? full : deficient)++;
  }
  EXPECT_GT(full, 300);
  EXPECT_GT(deficient, 150);
}

TEST(Solvers, RegistryKnowsBothTypes) {
  ProblemLayout layout(2, 1);
  layout.add_block("t", 0, 1, RowKind::Equality);
  EXPECT_EQ(make_solver("iTaSC::WDLSPriorVelSolver", layout)->type(), "iTaSC::WDLSPriorVelSolver");
  EXPECT_EQ(make_solver("itasc::HQPVelSolver", layout)->type(), "itasc::HQPVelSolver");
  EXPECT_EQ(make_solver("iTaSC::Nope", layout), nullptr);
  EXPECT_EQ(solver_types().size(), 2u);
}

}  // namespace
