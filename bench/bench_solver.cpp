// Solver benchmarks. Every case cycles through 16 nearby problems (the robot moving between
// cycles), so warm starts see realistic, not identical, problems.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <kdl/chain.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/utilities/svd_eigen_HH.hpp>
#include <random>
#include <vector>

#include "itasc/solver/problem.hpp"
#include "itasc/solver/solver.hpp"
#include "ratio.hpp"

namespace {

using namespace itasc::solver;
using Eigen::MatrixXd;
using Eigen::VectorXd;

ITASC_BENCH_TARGET("PR2Drawer/WDLS", 10.0);
ITASC_BENCH_TARGET("Arm7/HQP", 1.0 / 3.0);
ITASC_BENCH_TARGET("Humanoid35/HQP", 0.0, 200e3);

constexpr int kVariants = 16;

// A PR2-like right arm (link offsets of the PR2 description), optionally with the torso lift.
KDL::Chain pr2_arm(bool torso) {
  using KDL::Frame;
  using KDL::Joint;
  using KDL::Segment;
  using KDL::Vector;
  KDL::Chain c;
  if (torso) c.addSegment(Segment(Joint(Joint::TransZ), Frame(Vector(-0.05, 0, 0.739675))));
  c.addSegment(Segment(Joint(Joint::RotZ), Frame(Vector(0, -0.188, 0))));
  c.addSegment(Segment(Joint(Joint::RotY), Frame(Vector(0.1, 0, 0))));
  c.addSegment(Segment(Joint(Joint::RotX), Frame(Vector(0, 0, 0))));
  c.addSegment(Segment(Joint(Joint::RotY), Frame(Vector(0.4, 0, 0))));
  c.addSegment(Segment(Joint(Joint::RotX), Frame(Vector(0, 0, 0))));
  c.addSegment(Segment(Joint(Joint::RotY), Frame(Vector(0.321, 0, 0))));
  c.addSegment(Segment(Joint(Joint::RotX), Frame(Vector(0.18, 0, 0))));
  return c;
}

// Task Jacobians of the arm at configurations around q0.
std::vector<MatrixXd> arm_jacobians(bool torso, const VectorXd& q0, std::mt19937& rng) {
  const KDL::Chain chain = pr2_arm(torso);
  KDL::ChainJntToJacSolver jac(chain);
  std::vector<MatrixXd> out;
  std::normal_distribution<double> N(0.0, 0.02);
  for (int v = 0; v < kVariants; ++v) {
    KDL::JntArray q(chain.getNrOfJoints());
    for (unsigned j = 0; j < chain.getNrOfJoints(); ++j) q(j) = q0[j] + N(rng);
    KDL::Jacobian J(chain.getNrOfJoints());
    jac.JntToJac(q, J);
    out.push_back(J.data);
  }
  return out;
}

// The original iTaSC WDLSPriorVelSolver's computation: n x n projector, dynamic Eigen
// expressions, KDL's Householder SVD (as ChainIkSolverVel_wdls), matrices sized at setup.
class OriginalWdls {
 public:
  explicit OriginalWdls(const ProblemLayout& layout) : n_(layout.joints()) {
    P_.resize(n_, n_);
    for (int k = 0; k < layout.levels(); ++k) {
      const int m = layout.rows(k);
      U_.emplace_back(MatrixXd::Zero(m, n_));
      S_.emplace_back(VectorXd::Zero(n_));
      V_.emplace_back(MatrixXd::Zero(n_, n_));
      tmp_.emplace_back(VectorXd::Zero(n_));
    }
  }
  void solve(const Problem& p, VectorXd& qdot) {
    const double d = 1.0 / 5.75;
    const MatrixXd Lq_inv = p.joint_weight.cwiseSqrt().cwiseInverse().asDiagonal();
    P_.setIdentity();
    qdot.setZero();
    for (int k = 0; k < p.levels(); ++k) {
      const PriorityLevel& l = p.level(k);
      const auto ku = static_cast<std::size_t>(k);
      const MatrixXd Ly = l.weight.cwiseSqrt().asDiagonal();
      const MatrixXd Ap = l.A * P_;
      const MatrixXd M = Ly * Ap * Lq_inv;
      KDL::svd_eigen_HH(M, U_[ku], S_[ku], V_[ku], tmp_[ku]);
      const VectorXd ydc = l.ydot - l.A * qdot;
      const int q = std::min<int>(static_cast<int>(l.A.rows()), n_);
      double smin = S_[ku].head(q).minCoeff();
      double lambda = smin <= d / 2 ? d / 2 : (smin < d ? std::sqrt(smin * (d - smin)) : 0.0);
      VectorXd coef = VectorXd::Zero(n_);
      for (int i = 0; i < n_; ++i) coef[i] = S_[ku][i] / (S_[ku][i] * S_[ku][i] + lambda * lambda);
      qdot += Lq_inv * V_[ku] * coef.asDiagonal() * U_[ku].transpose() * Ly * ydc;
      KDL::svd_eigen_HH(Ap, U_[ku], S_[ku], V_[ku], tmp_[ku]);
      VectorXd inv(n_);
      for (int i = 0; i < n_; ++i) inv[i] = S_[ku][i] < 1e-9 ? 0.0 : 1.0 / S_[ku][i];
      P_ -= V_[ku] * inv.asDiagonal() * U_[ku].transpose() * Ap;
    }
  }

 private:
  int n_;
  MatrixXd P_;
  std::vector<MatrixXd> U_, V_;
  std::vector<VectorXd> S_, tmp_;
};

// Solves the case's problems in turn, one per iteration.
template <class S, class Case>
void solve_in_turn(benchmark::State& state, const Case& c, S& solver) {
  VectorXd qdot(c.layout.joints());
  int i = 0;
  for (auto _ : state) {
    solver.solve(c.problems[static_cast<std::size_t>(i++ % kVariants)], qdot);
    benchmark::DoNotOptimize(qdot.data());
  }
}

// ---- PR2 drawer: 8 joints, the 6-D handle task at priority 1, the 8-joint posture at 2 ------
struct Pr2Drawer {
  ProblemLayout layout{8, 2};
  std::vector<Problem> problems;
  Pr2Drawer() {
    const int pull = layout.add_block("pull_drawer_handle", 0, 6, RowKind::Equality);
    const int keep = layout.add_block("keep_joint_config", 1, 8, RowKind::Equality);
    std::mt19937 rng(2013);
    VectorXd q0(8);
    q0 << 0.1, -0.5, 0.3, -1.2, -1.4, 0.4, -0.6, 0.2;
    const auto J = arm_jacobians(true, q0, rng);
    std::normal_distribution<double> N(0.0, 0.1);
    for (int v = 0; v < kVariants; ++v) {
      Problem p(layout);
      p.A(pull) = J[static_cast<std::size_t>(v)];
      for (int i = 0; i < 6; ++i) p.ydot(pull)[i] = N(rng);
      p.A(keep).setIdentity();
      for (int i = 0; i < 8; ++i) p.ydot(keep)[i] = N(rng);
      p.weight(keep).setConstant(0.1);
      problems.push_back(std::move(p));
    }
  }
};

void PR2Drawer_WDLS_itasc(benchmark::State& state) {
  Pr2Drawer c;
  WdlsSolver solver(c.layout);
  solve_in_turn(state, c, solver);
  // Whether the case is in the damped region (σ_min < 1 / bound_max) or not.
  state.counters["sigma_min"] = solver.report().levels[0].sigma_min;
}
void PR2Drawer_WDLS_baseline(benchmark::State& state) {
  Pr2Drawer c;
  OriginalWdls solver(c.layout);
  solve_in_turn(state, c, solver);
}
BENCHMARK(PR2Drawer_WDLS_itasc)->Name("PR2Drawer/WDLS/itasc");
BENCHMARK(PR2Drawer_WDLS_baseline)->Name("PR2Drawer/WDLS/baseline");

// ---- 7-DOF arm: 6-D task + posture, 14 joint-limit bounds (HQP) vs WDLS without bounds -------
struct Arm7 {
  ProblemLayout layout{7, 2};
  std::vector<Problem> problems;
  Arm7() {
    const int task = layout.add_block("tool", 0, 6, RowKind::Equality);
    const int post = layout.add_block("posture", 1, 7, RowKind::Equality);
    std::mt19937 rng(7);
    VectorXd q0(7);
    q0 << -0.5, 0.3, -1.2, -2.09, -1.4, -1.975, -0.6;  // elbow and wrist near their limits
    const auto J = arm_jacobians(false, q0, rng);
    JointLimits lim;
    lim.q_min.resize(7);
    lim.q_max.resize(7);
    lim.q_min << -2.1, -0.35, -3.75, -2.12, -3.0, -2.0, -3.0;  // PR2 right arm ranges
    lim.q_max << 0.56, 1.29, 0.65, -0.15, 3.0, -0.1, 3.0;
    lim.qdot_max = VectorXd::Constant(7, 2.0);
    lim.margin = 0.02;
    lim.gain = 0.5;
    std::normal_distribution<double> N(0.0, 0.3);
    for (int v = 0; v < kVariants; ++v) {
      Problem p(layout);
      p.A(task) = J[static_cast<std::size_t>(v)];
      for (int i = 0; i < 6; ++i) p.ydot(task)[i] = N(rng);
      p.A(post).setIdentity();
      for (int i = 0; i < 7; ++i) p.ydot(post)[i] = N(rng);
      p.weight(post).setConstant(0.1);
      set_joint_bounds(p, q0, lim, 0.01);
      problems.push_back(std::move(p));
    }
  }
};

void Arm7_HQP_itasc(benchmark::State& state) {
  Arm7 c;
  HqpSolver solver(c.layout);
  solve_in_turn(state, c, solver);
}
void Arm7_HQP_baseline(benchmark::State& state) {
  Arm7 c;
  WdlsSolver solver(c.layout);
  solve_in_turn(state, c, solver);
}
BENCHMARK(Arm7_HQP_itasc)->Name("Arm7/HQP/itasc");
BENCHMARK(Arm7_HQP_baseline)->Name("Arm7/HQP/baseline");

// ---- Humanoid: 35 joints, 4 levels, 70 inequality rows --------------------------------------
// Level 0: two feet (12 equality rows) and 20 balance rows; level 1: two hands (12) and 20
// collision rows; level 2: gaze (3) and 30 joint-coupling rows; level 3: posture (35).
struct Humanoid35 {
  ProblemLayout layout{35, 4};
  std::vector<Problem> problems;
  Humanoid35() {
    const int n = 35;
    const int feet = layout.add_block("feet", 0, 12, RowKind::Equality);
    const int balance = layout.add_block("balance", 0, 20, RowKind::Inequality);
    const int hands = layout.add_block("hands", 1, 12, RowKind::Equality);
    const int collide = layout.add_block("collision", 1, 20, RowKind::Inequality);
    const int gaze = layout.add_block("gaze", 2, 3, RowKind::Equality);
    const int couple = layout.add_block("coupling", 2, 30, RowKind::Inequality);
    const int post = layout.add_block("posture", 3, 35, RowKind::Equality);
    std::mt19937 rng(35);
    std::normal_distribution<double> N(0.0, 1.0);
    // Kinematic structure: floating base 0-5, legs 6-17, torso 18-20, arms 21-34 (and the head
    // shares the torso); a task row touches the base and its limb only.
    auto rows = [&](int m, std::initializer_list<std::pair<int, int>> ranges) {
      MatrixXd A = MatrixXd::Zero(m, n);
      for (int i = 0; i < m; ++i)
        for (auto [a, b] : ranges)
          for (int j = a; j < b; ++j) A(i, j) = 0.5 * N(rng);
      return A;
    };
    const MatrixXd A_feet = rows(12, {{0, 18}});
    const MatrixXd A_bal = rows(20, {{0, 21}});
    const MatrixXd A_hands = rows(12, {{0, 6}, {18, 35}});
    const MatrixXd A_col = rows(20, {{18, 35}});
    const MatrixXd A_gaze = rows(3, {{0, 6}, {18, 21}});
    const MatrixXd A_cpl = rows(30, {{6, 35}});
    // A reference velocity meets every task and bound (each level feasible); the min-norm
    // solutions the levels prefer then press against part of the inequality rows.
    VectorXd ref0(n), dref(n), post0(n);
    for (int j = 0; j < n; ++j)
      ref0[j] = 0.4 * N(rng), dref[j] = 0.004 * N(rng), post0[j] = 0.3 * N(rng);
    for (int v = 0; v < kVariants; ++v) {
      Problem p(layout);
      const double s = 1.0 + 0.001 * v;
      const VectorXd ref = ref0 + v * dref;  // the state drifts from cycle to cycle
      p.A(feet) = s * A_feet;
      p.A(balance) = A_bal;
      p.A(hands) = s * A_hands;
      p.A(collide) = A_col;
      p.A(gaze) = A_gaze;
      p.A(couple) = A_cpl;
      p.A(post).setIdentity();
      p.ydot(feet) = p.A(feet) * ref;
      p.ydot(hands) = p.A(hands) * ref;
      p.ydot(gaze) = p.A(gaze) * ref;
      p.ydot(post) = post0;
      p.weight(post).setConstant(0.01);
      std::mt19937 brng(350);  // the same margins every cycle
      auto N = [&] { return std::normal_distribution<double>(0.0, 1.0)(brng); };
      const VectorXd bal = A_bal * ref, col = A_col * ref, cpl = A_cpl * ref;
      for (int i = 0; i < 20; ++i) p.lower(balance)[i] = bal[i] - 0.05 - 0.1 * std::abs(N());
      for (int i = 0; i < 20; ++i) p.upper(balance)[i] = bal[i] + 0.05 + 0.1 * std::abs(N());
      for (int i = 0; i < 20; ++i) p.lower(collide)[i] = col[i] - 0.05 * std::abs(N());
      for (int i = 0; i < 30; ++i) p.upper(couple)[i] = cpl[i] + 0.1 * std::abs(N());
      for (int j = 6; j < n; ++j) {
        p.qdot_min[j] = std::min(ref[j], 0.0) - 0.2 - 0.3 * std::abs(N());
        p.qdot_max[j] = std::max(ref[j], 0.0) + 0.2 + 0.3 * std::abs(N());
      }
      problems.push_back(std::move(p));
    }
  }
};

void Humanoid35_HQP_itasc(benchmark::State& state) {
  Humanoid35 c;
  HqpSolver solver(c.layout);
  VectorXd qdot(35);
  int i = 0;
  int active = 0, not_ok = 0;
  for (auto _ : state) {
    const Status s = solver.solve(c.problems[static_cast<std::size_t>(i++ % kVariants)], qdot);
    benchmark::DoNotOptimize(qdot.data());
    not_ok += s.ok() ? 0 : 1;
  }
  state.counters["not_ok"] = not_ok;
  for (const LevelReport& l : solver.report().levels)
    active += static_cast<int>((l.bound_multiplier.array() != 0.0).count() +
                               (l.row_multiplier.array() != 0.0).count());
  state.counters["active"] = active;
  state.counters["iterations"] = solver.report().iterations;
}
BENCHMARK(Humanoid35_HQP_itasc)->Name("Humanoid35/HQP/itasc");

}  // namespace
