// The hierarchical QP solver: KKT conditions of every level on thousands of seeded random
// problems, the hierarchy property, hard bounds, agreement with WDLS, infeasibility, no allocation.
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "helpers.hpp"

namespace {

using namespace itasc::solver;
using namespace itasc::solver::test;
using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr double kInf = std::numeric_limits<double>::infinity();

double at_tol(double b) { return 1e-9 * (1.0 + std::abs(b)); }
double outside(double v, double lo, double hi) { return v < lo ? v - lo : (v > hi ? v - hi : 0.0); }

struct Case {
  ProblemLayout layout{1, 1};
  std::unique_ptr<Problem> problem;
};

// Random levels of equality and inequality blocks (some rank-deficient, some one-sided, some
// impossible to satisfy), random joint weights and q̇ bounds that may exclude 0.
Case random_case(std::mt19937& rng, int max_joints = 10) {
  const int n = uniform_int(rng, 1, max_joints);
  const int nl = uniform_int(rng, 1, 4);
  Case c;
  c.layout = ProblemLayout(n, nl);
  for (int k = 0; k < nl; ++k) {
    const int nb = uniform_int(rng, 1, 3);
    for (int b = 0; b < nb; ++b)
      c.layout.add_block("L" + std::to_string(k) + "B" + std::to_string(b), k,
                         uniform_int(rng, 1, 5),
                         uniform_int(rng, 0, 1) ? RowKind::Inequality : RowKind::Equality);
  }
  c.problem = std::make_unique<Problem>(c.layout);
  Problem& p = *c.problem;
  for (int j = 0; j < n; ++j)
    p.joint_weight[j] = uniform_int(rng, 0, 1) ? 1.0 : uniform(rng, 0.3, 3.0);
  for (int j = 0; j < n; ++j) {
    if (uniform_int(rng, 0, 4) == 0) continue;  // unbounded joint
    p.qdot_min[j] = uniform(rng, -2.0, 0.3);
    p.qdot_max[j] = p.qdot_min[j] + uniform(rng, 0.0, 3.0);
  }
  for (int id = 0; id < static_cast<int>(c.layout.blocks().size()); ++id) {
    const RowBlock& b = c.layout.block(id);
    const int rank = uniform_int(rng, 0, 3) == 0 ? uniform_int(rng, 1, b.rows) : b.rows;
    p.A(id) = random_rows(rng, b.rows, n, rank);
    for (int i = 0; i < b.rows; ++i) {
      p.ydot(id)[i] = uniform(rng, -1.5, 1.5);
      const double mid = uniform(rng, -1.5, 1.5), half = uniform(rng, 0.0, 1.0);
      p.lower(id)[i] = uniform_int(rng, 0, 5) == 0 ? -kInf : mid - half;
      p.upper(id)[i] = uniform_int(rng, 0, 5) == 0 ? kInf : mid + half;
      p.weight(id)[i] = uniform(rng, 0.2, 3.0);
    }
  }
  return c;
}

// Checks the KKT conditions of every level of the solution in `report`, rebuilding each level's
// QP from the problem: stationarity (with the reported multipliers, the fixed rows' multipliers
// free), primal feasibility, dual feasibility and complementarity. Returns "" or what failed.
std::string check_kkt(const Problem& p, const Report& report) {
  const int n = p.joints();
  const double tol = 1e-7;
  std::vector<int> level_offset;
  int off = 0;
  for (int k = 0; k < p.levels(); ++k) level_offset.push_back(off), off += p.level(k).A.rows();
  MatrixXd F(0, n);  // fixed rows so far
  VectorXd Fv(0);    // their values
  struct Hard {
    VectorXd a;
    double lo, hi;
    int global;
  };
  std::vector<Hard> hard;  // inequality rows of higher levels
  for (int k = 0; k < p.levels(); ++k) {
    const PriorityLevel& l = p.level(k);
    const LevelReport& rep = report.levels[static_cast<std::size_t>(k)];
    const VectorXd& prev =
        k == 0 ? report.qdot_start : report.levels[static_cast<std::size_t>(k - 1)].qdot;
    const VectorXd& q = rep.qdot;
    const std::string where = "level " + std::to_string(k) + ": ";
    // Gradient of the level objective.
    VectorXd grad = rep.damping * rep.damping * p.joint_weight.cwiseProduct(q - prev);
    for (int i = 0; i < l.A.rows(); ++i) {
      if (!l.active[static_cast<std::size_t>(i)] || l.weight[i] == 0.0) continue;
      const double v = l.A.row(i).dot(q);
      const double r = l.kind[static_cast<std::size_t>(i)] == RowKind::Inequality
                           ? outside(v, l.lower[i], l.upper[i])
                           : v - l.ydot[i];
      grad += l.weight[i] * r * l.A.row(i).transpose();
    }
    VectorXd stat = grad;
    for (int j = 0; j < n; ++j) {
      const double lam = rep.bound_multiplier[j];
      stat[j] += lam;
      if (q[j] < p.qdot_min[j] - 1e-9 || q[j] > p.qdot_max[j] + 1e-9)
        return where + "q̇ bound violated";
      if (lam > tol && q[j] < p.qdot_max[j] - 1e-7) return where + "upper multiplier off the bound";
      if (lam < -tol && q[j] > p.qdot_min[j] + 1e-7)
        return where + "lower multiplier off the bound";
    }
    std::vector<char> is_hard(static_cast<std::size_t>(off), 0);
    for (const Hard& h : hard) {
      is_hard[static_cast<std::size_t>(h.global)] = 1;
      const double lam = rep.row_multiplier[h.global];
      const double v = h.a.dot(q);
      stat += lam * h.a;
      if (v < h.lo - at_tol(h.lo) - 1e-9 || v > h.hi + at_tol(h.hi) + 1e-9)
        return where + "a higher level's inequality row left its (relaxed) bounds by " + [&] {
          std::ostringstream o;
          o << outside(v, h.lo, h.hi);
          return o.str();
        }();
      if (lam > tol && v < h.hi - 1e-7) return where + "upper row multiplier off the bound";
      if (lam < -tol && v > h.lo + 1e-7) return where + "lower row multiplier off the bound";
    }
    for (int g = 0; g < off; ++g)
      if (!is_hard[static_cast<std::size_t>(g)] && rep.row_multiplier[g] != 0.0)
        return where + "a multiplier on a row that is not a hard constraint";
    // Stationarity: stat lies in the span of the fixed rows.
    VectorXd res = stat;
    if (F.rows() > 0) {
      Eigen::JacobiSVD<MatrixXd> svd(F, Eigen::ComputeFullV);
      const VectorXd& s = svd.singularValues();
      for (int i = 0; i < s.size(); ++i)
        if (s[i] > 1e-8) res -= svd.matrixV().col(i) * svd.matrixV().col(i).dot(res);
      if ((F * q - Fv).lpNorm<Eigen::Infinity>() > 1e-7 * (1.0 + Fv.lpNorm<Eigen::Infinity>()))
        return where + "a higher level's fixed row changed";
    }
    const double scale = 1.0 + grad.lpNorm<Eigen::Infinity>() +
                         rep.bound_multiplier.lpNorm<Eigen::Infinity>() +
                         rep.row_multiplier.lpNorm<Eigen::Infinity>();
    if (res.lpNorm<Eigen::Infinity>() > tol * scale)
      return where + "stationarity residual " + std::to_string(res.lpNorm<Eigen::Infinity>());
    // What this level fixes and keeps for the levels below, as the solver documents it.
    for (int i = 0; i < l.A.rows(); ++i) {
      if (!l.active[static_cast<std::size_t>(i)] || l.weight[i] == 0.0) continue;
      const double v = l.A.row(i).dot(q);
      // Equality rows and the inequality rows violated beyond the feasibility tolerance are fixed
      // at the value reached; the other inequality rows become hard constraints, a violated
      // bound relaxed to the value reached.
      bool fix = l.kind[static_cast<std::size_t>(i)] == RowKind::Equality;
      if (!fix) {
        if (!std::isfinite(l.lower[i]) && !std::isfinite(l.upper[i])) continue;
        const double b = v < l.lower[i] ? l.lower[i] : l.upper[i];
        fix = outside(v, l.lower[i], l.upper[i]) != 0.0 &&
              std::abs(v - b) > HqpOptions{}.feasibility_tolerance * (1.0 + std::abs(b));
      }
      if (!fix) {
        hard.push_back({l.A.row(i).transpose(), std::min(l.lower[i], v), std::max(l.upper[i], v),
                        level_offset[static_cast<std::size_t>(k)] + i});
      } else {
        F.conservativeResize(F.rows() + 1, n);
        F.row(F.rows() - 1) = l.A.row(i);
        Fv.conservativeResize(Fv.size() + 1);
        Fv[Fv.size() - 1] = v;
      }
    }
  }
  return "";
}

TEST(Hqp, KktHoldsAtEveryLevelOnRandomProblems) {
  std::mt19937 rng(1986);
  int infeasible = 0, active_bounds = 0, active_rows = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    Case c = random_case(rng);
    HqpSolver solver(c.layout);
    VectorXd qdot(c.layout.joints());
    const Status s = solver.solve(*c.problem, qdot);
    ASSERT_TRUE(s.ok() || s.code == StatusCode::InfeasibleAtLevel)
        << "trial " << trial << ": " << s.reason;
    for (const LevelReport& l : solver.report().levels)
      ASSERT_EQ(l.code, s.ok()                                    ? StatusCode::Ok
                        : l.code == StatusCode::InfeasibleAtLevel ? l.code
                                                                  : StatusCode::Ok)
          << "trial " << trial;
    if (!s.ok()) ++infeasible;
    const std::string kkt = check_kkt(*c.problem, solver.report());
    ASSERT_EQ(kkt, "") << "trial " << trial << [&] {
      std::ostringstream o;
      o << " status " << s.reason << " n " << qdot.size();
      for (int k = 0; k < c.problem->levels(); ++k) {
        auto& L = solver.report().levels[k];
        o << "\n L" << k << " it " << L.iterations << " dof " << L.dof_available << " kinds ";
        for (auto kk : c.problem->level(k).kind) o << (kk == RowKind::Inequality ? 'I' : 'E');
        o << " bm " << L.bound_multiplier.transpose() << " rm " << L.row_multiplier.transpose();
      }
      return o.str();
    }();
    for (int j = 0; j < qdot.size(); ++j) {
      ASSERT_GE(qdot[j], c.problem->qdot_min[j] - 1e-9);
      ASSERT_LE(qdot[j], c.problem->qdot_max[j] + 1e-9);
    }
    for (const LevelReport& l : solver.report().levels) {
      active_bounds += (l.bound_multiplier.array() != 0.0).count();
      active_rows += (l.row_multiplier.array() != 0.0).count();
    }
    // The next cycle, warm-started from this one's active sets, on a problem that moved a little.
    Problem& p = *c.problem;
    for (int k = 0; k < p.levels(); ++k) p.level(k).A *= 1.0 + 1e-3 * uniform(rng, -1.0, 1.0);
    p.qdot_min.array() -= 1e-3 * uniform(rng, 0.0, 1.0);
    const Status sw = solver.solve(p, qdot);
    ASSERT_TRUE(sw.ok() || sw.code == StatusCode::InfeasibleAtLevel)
        << "trial " << trial << " warm: " << sw.reason;
    ASSERT_EQ(check_kkt(p, solver.report()), "") << "trial " << trial << " warm";
    for (int j = 0; j < qdot.size(); ++j) {
      ASSERT_GE(qdot[j], p.qdot_min[j] - 1e-9);
      ASSERT_LE(qdot[j], p.qdot_max[j] + 1e-9);
    }
  }
  // The random problems exercise what the conditions are about.
  EXPECT_GT(infeasible, 300);
  EXPECT_GT(active_bounds, 1000);
  EXPECT_GT(active_rows, 200);
}

// One cycle and the next on a random problem: a cold solve, then a warm one after a small change;
// "" or what failed (status, KKT conditions, q̇ bounds).
std::string cold_and_warm_cycle(std::mt19937& rng) {
  Case c = random_case(rng);
  Problem& p = *c.problem;
  HqpSolver solver(c.layout);
  VectorXd qdot(c.layout.joints());
  for (const char* cycle : {"cold: ", "warm: "}) {
    const Status s = solver.solve(p, qdot);
    if (!s.ok() && s.code != StatusCode::InfeasibleAtLevel) return cycle + std::string(s.reason);
    if (std::string kkt = check_kkt(p, solver.report()); !kkt.empty()) return cycle + kkt;
    for (int j = 0; j < qdot.size(); ++j)
      if (qdot[j] < p.qdot_min[j] - 1e-9 || qdot[j] > p.qdot_max[j] + 1e-9)
        return cycle + std::string("q̇ bound violated");
    for (int k = 0; k < p.levels(); ++k) p.level(k).A *= 1.0 + 1e-3 * uniform(rng, -1.0, 1.0);
    p.qdot_min.array() -= 1e-3 * uniform(rng, 0.0, 1.0);
  }
  return "";
}

// These seeds' problems include levels that cannot satisfy their inequality rows and press against
// several q̇ bounds with large multipliers: the next level is then pinned by bounds whose normals
// are nearly dependent (to ~damping²) in the null space it works in, and an equality-constrained
// QP solved through the Schur complement met them only to ~1e-6.
TEST(Hqp, KktHoldsWhenAConflictingLevelPinsTheNextOne) {
  for (unsigned seed : {8u, 18u, 27u, 35u, 36u}) {
    std::mt19937 rng(seed);
    for (int trial = 0; trial < 3000; ++trial)
      ASSERT_EQ(cold_and_warm_cycle(rng), "") << "seed " << seed << " trial " << trial;
  }
}

// A level's optimum is not degraded by the levels below it: solving only levels 0..k gives the
// same residual at every level <= k as solving all of them.
// Each level reports sqrt(Σ w r²) over its rows at the q̇ the higher levels left to it (the
// solver derives it from the rows it reduces; here from the definition), also for rows switched
// off or without weight (no residual) and inequality rows inside their bounds.
TEST(Hqp, ResidualBeforeIsThatOfTheHigherLevelsVelocity) {
  std::mt19937 rng(41);
  for (int trial = 0; trial < 300; ++trial) {
    Case c = random_case(rng);
    Problem& p = *c.problem;
    for (int k = 0; k < p.levels(); ++k) {
      PriorityLevel& l = p.level(k);
      for (int i = 0; i < l.A.rows(); ++i) {
        if (uniform_int(rng, 0, 6) == 0) l.active[static_cast<std::size_t>(i)] = 0;
        if (uniform_int(rng, 0, 6) == 0) l.weight[i] = 0.0;
      }
    }
    HqpSolver solver(c.layout);
    VectorXd q(p.joints());
    (void)solver.solve(p, q);
    const Report& rep = solver.report();
    for (int k = 0; k < p.levels(); ++k) {
      const PriorityLevel& l = p.level(k);
      const VectorXd& prev =
          k == 0 ? rep.qdot_start : rep.levels[static_cast<std::size_t>(k - 1)].qdot;
      double s = 0.0;
      for (int i = 0; i < l.A.rows(); ++i) {
        if (!l.active[static_cast<std::size_t>(i)]) continue;
        const double v = l.A.row(i).dot(prev);
        const double r = l.kind[static_cast<std::size_t>(i)] == RowKind::Inequality
                             ? outside(v, l.lower[i], l.upper[i])
                             : v - l.ydot[i];
        s += l.weight[i] * r * r;
      }
      ASSERT_NEAR(rep.levels[static_cast<std::size_t>(k)].residual_norm_before, std::sqrt(s),
                  1e-12 * (1.0 + std::sqrt(s)))
          << "trial " << trial << " level " << k;
    }
  }
}

TEST(Hqp, LowerLevelsDoNotDegradeHigherOnes) {
  std::mt19937 rng(77);
  for (int trial = 0; trial < 1000; ++trial) {
    Case c = random_case(rng);
    Problem& p = *c.problem;
    if (p.levels() < 2) continue;
    HqpSolver solver(c.layout);
    VectorXd full(p.joints()), upto(p.joints());
    (void)solver.solve(p, full);
    std::vector<double> full_res;
    for (const LevelReport& l : solver.report().levels) full_res.push_back(l.residual_norm);
    const int keep = uniform_int(rng, 0, p.levels() - 2);
    for (int id = 0; id < static_cast<int>(c.layout.blocks().size()); ++id)
      if (c.layout.block(id).level > keep) p.set_active(id, false);
    HqpSolver alone(c.layout);
    (void)alone.solve(p, upto);
    for (int k = 0; k <= keep; ++k) {
      const double a = alone.report().levels[static_cast<std::size_t>(k)].residual_norm;
      EXPECT_LE(full_res[static_cast<std::size_t>(k)], a + 1e-7 * (1.0 + a))
          << "trial " << trial << " level " << k;
    }
  }
}

TEST(Hqp, EqualityOnlyAgreesWithUndampedWdls) {
  std::mt19937 rng(5);
  int compared = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const int n = uniform_int(rng, 2, 10);
    const int nl = uniform_int(rng, 1, 3);
    ProblemLayout layout(n, nl);
    int left = n;
    std::vector<int> ids;
    for (int k = 0; k < nl && left > 0; ++k) {
      const int m = uniform_int(rng, 1, left);
      left -= m;
      ids.push_back(layout.add_block("L" + std::to_string(k), k, m, RowKind::Equality));
    }
    Problem p(layout);
    const bool single = nl == 1;
    for (int j = 0; j < n; ++j) p.joint_weight[j] = single ? uniform(rng, 0.3, 3.0) : 1.0;
    for (int id : ids) {
      p.A(id) = random_rows(rng, layout.block(id).rows, n, n);
      for (int i = 0; i < layout.block(id).rows; ++i) {
        p.ydot(id)[i] = uniform(rng, -1.0, 1.0);
        p.weight(id)[i] = uniform(rng, 0.3, 3.0);
      }
    }
    WdlsSolver wdls(layout, WdlsOptions{1e12});
    HqpOptions ho;
    ho.damping = 1e-7;
    HqpSolver hqp(layout, ho);
    VectorXd a(n), b(n);
    ASSERT_TRUE(wdls.solve(p, a).ok());
    bool undamped = true;
    for (const LevelReport& l : wdls.report().levels) undamped = undamped && l.damping == 0.0;
    if (!undamped || a.norm() > 1e3) continue;  // a level with σ_min < 1e-12: no undamped answer
    ASSERT_TRUE(hqp.solve(p, b).ok());
    EXPECT_LE((a - b).lpNorm<Eigen::Infinity>(), 1e-6 * (1.0 + a.norm())) << "trial " << trial;
    ++compared;
  }
  EXPECT_GT(compared, 450);
}

TEST(Hqp, InfeasibleProblemsAreReported) {
  ProblemLayout layout(2, 2);
  const int task = layout.add_block("task", 0, 1, RowKind::Equality);
  const int lim = layout.add_block("limit", 1, 1, RowKind::Inequality);
  Problem p(layout);
  HqpSolver solver(layout);
  VectorXd qdot(2);
  p.A(task) << 1, 0;
  p.ydot(task) << 1.0;
  p.A(lim) << 1, 0;
  p.upper(lim) << 0.0;  // contradicts the higher task
  Status s = solver.solve(p, qdot);
  EXPECT_EQ(s.code, StatusCode::InfeasibleAtLevel);
  EXPECT_EQ(s.level, 1);
  EXPECT_EQ(s.reason,
            "inequality rows of this level cannot all hold given the higher levels and the q̇ "
            "bounds; q̇ minimises their weighted violation");
  EXPECT_NEAR(qdot[0], 1.0 / (1.0 + 1e-6), 1e-12);  // the task keeps priority (damped by 1e-3)
  EXPECT_EQ(solver.report().levels[1].state[0], RowState::AboveUpper);

  // The same row at the top level against the q̇ bounds: least violation at the bound.
  p.set_active(task, false);
  p.lower(lim) << 2.0;
  p.upper(lim) << kInf;
  p.qdot_max << 1.0, 1.0;
  s = solver.solve(p, qdot);
  EXPECT_EQ(s.code, StatusCode::InfeasibleAtLevel);
  EXPECT_EQ(s.level, 1);
  EXPECT_DOUBLE_EQ(qdot[0], 1.0);
  EXPECT_EQ(solver.report().bounds[0], RowState::AtUpper);

  // Empty q̇ bounds: nothing to start from.
  p.qdot_min << 0.0, 2.0;
  s = solver.solve(p, qdot);
  EXPECT_EQ(s.code, StatusCode::InfeasibleAtLevel);
  EXPECT_EQ(s.level, -1);
  EXPECT_EQ(qdot, VectorXd::Zero(2));

  // Feasible again.
  p.qdot_min << -1.0, -1.0;
  p.lower(lim) << 0.5;
  s = solver.solve(p, qdot);
  EXPECT_TRUE(s.ok()) << s.reason;
  EXPECT_NEAR(qdot[0], 0.5 / (1.0 + 1e-6), 1e-12);  // met up to the damping's pull towards 0
  EXPECT_EQ(solver.report().levels[1].state[0], RowState::BelowLower);
}

TEST(Hqp, SingularTaskGivesBoundedVelocity) {
  ProblemLayout layout(2, 1);
  const int t = layout.add_block("t", 0, 2, RowKind::Equality);
  Problem p(layout);
  HqpSolver solver(layout);
  VectorXd qdot(2);
  for (double eps : {1e-2, 1e-4, 1e-6, 1e-9, 0.0}) {
    p.A(t) << 1, 0, 0, eps;
    p.ydot(t) << 0.0, 1.0;
    ASSERT_TRUE(solver.solve(p, qdot).ok());
    EXPECT_LE(std::abs(qdot[1]), 1.0 / (2 * 1e-3) + 1e-9) << eps;
  }
}

TEST(Hqp, WarmStartReusesTheActiveSetAndChangesNothing) {
  std::mt19937 rng(11);
  int one_iteration = 0, levels_seen = 0;
  for (int trial = 0; trial < 300; ++trial) {
    Case c = random_case(rng);
    Problem& p = *c.problem;
    HqpSolver warm(c.layout);
    HqpOptions cold_opt;
    cold_opt.warm_start = false;
    HqpSolver cold(c.layout, cold_opt);
    VectorXd a(p.joints()), b(p.joints());
    (void)warm.solve(p, a);
    for (int step = 0; step < 5; ++step) {
      for (int k = 0; k < p.levels(); ++k) p.level(k).A *= 1.0 + 1e-4 * uniform(rng, -1.0, 1.0);
      const Status sw = warm.solve(p, a);
      const Status sc = cold.solve(p, b);
      ASSERT_EQ(sw.code, sc.code);
      // Same optimum; the paths round differently on levels conditioned by damping² = 1e-6.
      ASSERT_LE((a - b).lpNorm<Eigen::Infinity>(), 1e-6 * (1.0 + b.norm())) << "trial " << trial;
      for (const LevelReport& l : warm.report().levels) {
        if (l.iterations == 0) continue;
        ++levels_seen;
        if (l.iterations == 1) ++one_iteration;
      }
    }
  }
  EXPECT_GT(one_iteration, levels_seen * 8 / 10);  // small changes: the previous active set holds
}

TEST(Hqp, SolveAllocatesNothing) {
  std::mt19937 rng(13);
  for (int trial = 0; trial < 30; ++trial) {
    Case c = random_case(rng);
    HqpSolver solver(c.layout);
    VectorXd qdot(c.layout.joints());
    (void)solver.solve(*c.problem, qdot);
    for (int k = 0; k < c.problem->levels(); ++k) c.problem->level(k).A *= 0.9;
    const std::size_t n = allocations_during([&] { (void)solver.solve(*c.problem, qdot); });
    EXPECT_EQ(n, 0u) << "trial " << trial;
    solver.reset_warm_start();
    EXPECT_EQ(allocations_during([&] { (void)solver.solve(*c.problem, qdot); }), 0u);
  }
}

// A humanoid-size problem shaped as the Humanoid35 benchmark: 35 joints (floating base 0-5
// unbounded, legs 6-17, torso 18-20, arms 21-34), 4 levels, 70 inequality rows. Level 0: feet (12
// equality rows) and 20 balance rows; level 1: hands (12) and 20 collision rows; level 2: gaze (3)
// and 30 coupling rows; level 3: posture (35). A reference velocity `ref` meets every equality
// task exactly and every inequality row and q̇ bound with a margin, so every level is feasible.
// `variants` problems drift from cycle to cycle as the benchmark's do.
struct HumanoidCase {
  ProblemLayout layout{35, 4};
  std::vector<Problem> problems;
  std::vector<VectorXd> refs;
};

HumanoidCase humanoid_case(unsigned seed, int variants) {
  HumanoidCase c;
  const int n = 35;
  const int feet = c.layout.add_block("feet", 0, 12, RowKind::Equality);
  const int balance = c.layout.add_block("balance", 0, 20, RowKind::Inequality);
  const int hands = c.layout.add_block("hands", 1, 12, RowKind::Equality);
  const int collide = c.layout.add_block("collision", 1, 20, RowKind::Inequality);
  const int gaze = c.layout.add_block("gaze", 2, 3, RowKind::Equality);
  const int couple = c.layout.add_block("coupling", 2, 30, RowKind::Inequality);
  const int post = c.layout.add_block("posture", 3, 35, RowKind::Equality);
  std::mt19937 rng(seed);
  std::normal_distribution<double> N(0.0, 1.0);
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
  VectorXd ref0(n), dref(n), post0(n);
  for (int j = 0; j < n; ++j)
    ref0[j] = 0.4 * N(rng), dref[j] = 0.004 * N(rng), post0[j] = 0.3 * N(rng);
  for (int v = 0; v < variants; ++v) {
    Problem p(c.layout);
    const double s = 1.0 + 0.001 * v;
    const VectorXd ref = ref0 + v * dref;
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
    std::mt19937 brng(seed * 10);  // the same margins every cycle
    auto M = [&] { return std::abs(std::normal_distribution<double>(0.0, 1.0)(brng)); };
    const VectorXd bal = A_bal * ref, col = A_col * ref, cpl = A_cpl * ref;
    for (int i = 0; i < 20; ++i) p.lower(balance)[i] = bal[i] - 0.05 - 0.1 * M();
    for (int i = 0; i < 20; ++i) p.upper(balance)[i] = bal[i] + 0.05 + 0.1 * M();
    for (int i = 0; i < 20; ++i) p.lower(collide)[i] = col[i] - 0.05 * M();
    for (int i = 0; i < 30; ++i) p.upper(couple)[i] = cpl[i] + 0.1 * M();
    for (int j = 6; j < n; ++j) {
      p.qdot_min[j] = std::min(ref[j], 0.0) - 0.2 - 0.3 * M();
      p.qdot_max[j] = std::max(ref[j], 0.0) + 0.2 + 0.3 * M();
    }
    c.problems.push_back(std::move(p));
    c.refs.push_back(ref);
  }
  return c;
}

// Level k's objective as HqpOptions documents it, at q, with x the q̇ the levels above left.
double level_objective(const Problem& p, int k, double damping, const VectorXd& x,
                       const VectorXd& q) {
  const PriorityLevel& l = p.level(k);
  double f = 0.0;
  for (int i = 0; i < l.A.rows(); ++i) {
    if (!l.active[static_cast<std::size_t>(i)]) continue;
    const double v = l.A.row(i).dot(q);
    const double r = l.kind[static_cast<std::size_t>(i)] == RowKind::Inequality
                         ? outside(v, l.lower[i], l.upper[i])
                         : v - l.ydot[i];
    f += 0.5 * l.weight[i] * r * r;
  }
  return f +
         0.5 * damping * damping * (q - x).cwiseProduct(p.joint_weight.cwiseSqrt()).squaredNorm();
}

// Every level of a feasible problem is feasible: the solve is Ok, the q̇ bounds hold, and each
// level does at least as well as the reference allows. Level k minimises its objective f_k over a
// set that contains ref_k, the reference moved (least norm) onto the values the levels above fixed
// for their equality rows; so f_k(q̇_k) <= f_k(ref_k). At level 0, ref_0 = ref meets every row, so
// the weighted task residual is at most damping · ‖Lq (ref − q̇_start)‖ (about 2e-3 here, the
// worst case of a near-singular task; well-conditioned rows do far better, ~damping²).
TEST(Hqp, FeasibleHumanoidIsFeasibleAtEveryLevel) {
  int compared = 0, skipped = 0;
  for (unsigned seed : {35u, 1u, 2u, 3u, 4u, 5u, 6u, 7u}) {
    HumanoidCase c = humanoid_case(seed, 16);
    const int n = c.layout.joints();
    for (bool warm : {true, false}) {
      HqpOptions opt;
      opt.warm_start = warm;
      HqpSolver solver(c.layout, opt);
      VectorXd qdot(n);
      for (std::size_t v = 0; v < c.problems.size(); ++v) {
        const Problem& p = c.problems[v];
        const VectorXd& ref = c.refs[v];
        const std::string where = "seed " + std::to_string(seed) + " variant " + std::to_string(v) +
                                  (warm ? " warm" : " cold");
        Status s;
        EXPECT_EQ(allocations_during([&] { s = solver.solve(p, qdot); }), 0u) << where;
        ASSERT_EQ(s.code, StatusCode::Ok) << where << ": level " << s.level << ": " << s.reason;
        const Report& rep = solver.report();
        for (int j = 0; j < n; ++j) {
          ASSERT_GE(qdot[j], p.qdot_min[j] - 1e-9) << where << " joint " << j;
          ASSERT_LE(qdot[j], p.qdot_max[j] + 1e-9) << where << " joint " << j;
        }
        const double mu = rep.levels[0].damping;
        const VectorXd lq = p.joint_weight.cwiseSqrt();
        ASSERT_LE(rep.levels[0].residual_norm, mu * (ref - rep.qdot_start).cwiseProduct(lq).norm())
            << where;
        MatrixXd F(0, n);  // equality rows of the levels above, fixed at the values they reached
        VectorXd Fv(0);
        for (int k = 0; k < p.levels(); ++k) {
          const VectorXd& x =
              k == 0 ? rep.qdot_start : rep.levels[static_cast<std::size_t>(k - 1)].qdot;
          VectorXd ref_k = ref;
          if (F.rows() > 0) ref_k += F.completeOrthogonalDecomposition().solve(Fv - F * ref);
          // ref_k must be admissible for level k: q̇ bounds and the higher inequality rows.
          bool admissible = (ref_k.array() >= p.qdot_min.array()).all() &&
                            (ref_k.array() <= p.qdot_max.array()).all();
          for (int h = 0; h < k; ++h) {
            const PriorityLevel& l = p.level(h);
            for (int i = 0; i < l.A.rows(); ++i)
              if (l.kind[static_cast<std::size_t>(i)] == RowKind::Inequality &&
                  outside(l.A.row(i).dot(ref_k), l.lower[i], l.upper[i]) != 0.0)
                admissible = false;
          }
          if (admissible) {
            ++compared;
            const VectorXd& q = rep.levels[static_cast<std::size_t>(k)].qdot;
            // 1e-12: rounding of objectives of order 1e-6.
            EXPECT_LE(level_objective(p, k, mu, x, q), level_objective(p, k, mu, x, ref_k) + 1e-12)
                << where << " level " << k;
          } else {
            ++skipped;
          }
          const PriorityLevel& l = p.level(k);
          for (int i = 0; i < l.A.rows(); ++i) {
            if (l.kind[static_cast<std::size_t>(i)] != RowKind::Equality) continue;
            F.conservativeResize(F.rows() + 1, n);
            F.row(F.rows() - 1) = l.A.row(i);
            Fv.conservativeResize(Fv.size() + 1);
            Fv[Fv.size() - 1] = l.A.row(i).dot(rep.levels[static_cast<std::size_t>(k)].qdot);
          }
        }
      }
    }
  }
  EXPECT_GT(compared, 40 * skipped);  // the reference's margins keep ref_k admissible
}

// A joint-limit task written as inequality rows that repeat the q̇ bounds: at the limits both
// hold with equality, and the copy lies in the span of the working set. It must not enter (the
// working set would turn singular and the multipliers meaningless).
TEST(Hqp, RowsRepeatingActiveBoundsKeepTheWorkingSetRegular) {
  std::mt19937 rng(3);
  int limited = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const int n = uniform_int(rng, 3, 8);
    ProblemLayout layout(n, 2);
    const int reach = layout.add_block("reach", 0, 1, RowKind::Equality);
    const int lim = layout.add_block("joint_limit", 0, n, RowKind::Inequality);
    const int post = layout.add_block("posture", 1, n, RowKind::Equality);
    Problem p(layout);
    p.A(reach) = random_rows(rng, 1, n, 1);
    p.ydot(reach)[0] = 20.0;  // far beyond the limits: several joints end at a bound
    for (int j = 0; j < n; ++j) p.qdot_min[j] = -1.0, p.qdot_max[j] = uniform(rng, 0.5, 1.5);
    p.A(lim).setIdentity();
    p.lower(lim) = p.qdot_min;
    p.upper(lim) = p.qdot_max;
    p.A(post).setIdentity();
    for (int j = 0; j < n; ++j) p.ydot(post)[j] = uniform(rng, -3.0, 3.0);
    HqpSolver solver(layout);
    VectorXd qdot(n);
    const Status s = solver.solve(p, qdot);
    ASSERT_TRUE(s.ok()) << "trial " << trial << ": " << s.reason;
    ASSERT_EQ(check_kkt(p, solver.report()), "") << "trial " << trial;
    for (int j = 0; j < n; ++j) {
      ASSERT_GE(qdot[j], p.qdot_min[j] - 1e-9);
      ASSERT_LE(qdot[j], p.qdot_max[j] + 1e-9);
    }
    limited += (solver.report().levels[1].bound_multiplier.array() != 0.0).count() > 0;
  }
  EXPECT_GT(limited, 500);  // the lower level presses against the limits
}

TEST(Hqp, JointBoundsFromPositionLimitsHold) {
  ProblemLayout layout(3, 1);
  const int t = layout.add_block("reach", 0, 3, RowKind::Equality);
  Problem p(layout);
  p.A(t).setIdentity();
  p.ydot(t) << 5.0, -5.0, 0.1;
  JointLimits lim;
  lim.q_min = VectorXd::Constant(3, -1.0);
  lim.q_max = VectorXd::Constant(3, 1.0);
  lim.qdot_max = VectorXd::Constant(3, 2.0);
  lim.margin = 0.05;
  VectorXd q(3);
  q << 0.945, -0.5, 0.0;
  ASSERT_TRUE(set_joint_bounds(p, q, lim, 0.01).ok());
  HqpSolver solver(layout);
  VectorXd qdot(3);
  ASSERT_TRUE(solver.solve(p, qdot).ok());
  EXPECT_NEAR(qdot[0], (1.0 - 0.05 - 0.945) / 0.01, 1e-12);  // stops at the margin
  EXPECT_NEAR(qdot[1], -2.0, 1e-12);                         // velocity limit
  EXPECT_NEAR(qdot[2], 0.1 / (1.0 + 1e-6), 1e-12);
  EXPECT_EQ(solver.report().bounds[0], RowState::AtUpper);
  EXPECT_EQ(solver.report().bounds[1], RowState::AtLower);
  EXPECT_EQ(solver.report().bounds[2], RowState::Inside);
}

}  // namespace
