// Hierarchical QP velocity solver: a lexicographic cascade of strictly convex QPs.
//
// Level k works in z, q̇ = x + Z z, with Z an orthonormal basis of the null space of the rows the
// levels above fixed (their equality rows and their violated inequality rows, at the values they
// reached). Its QP:
//   min ½ Σ_eq w (a q̇ − ẏ)² + ½ Σ_ineq w dist(a q̇, [l, u])² + ½ μ² zᵀ ZᵀWqZ z
//   s.t. the q̇ bounds and the inequality rows the levels above satisfied (hard constraints).
// The distance term is the slack formulation with the slacks eliminated: an inequality row of
// the level is either free (inside its bounds, a constraint that may block a step) or soft (in
// the objective with its violated bound as target). Primal active set: every iterate is feasible;
// an equality-constrained QP per iteration (Cholesky of the reduced Hessian and of the Schur
// complement of the working set); a blocking constraint enters, a wrong-signed multiplier or a
// soft row back inside its bounds leaves. Warm start: the previous solve's working set and soft
// rows are tried first and kept when they satisfy the KKT conditions.
#include <algorithm>
#include <cmath>
#include <limits>

#include "common.hpp"
#include "dense.hpp"
#include "itasc/solver/solver.hpp"

namespace itasc::solver {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

struct HqpSolver::Impl {
  ProblemLayout layout;
  HqpOptions options;
  Report report;
  int n, levels, total;
  std::vector<int> level_offset;  // global row index of each level's first row

  // Null-space basis and current point.
  Eigen::MatrixXd Z;
  Eigen::VectorXd x, x_prev;

  // Hard constraints: rows G (n + total), bounds, ids (joint j: j; row g: n + g).
  Eigen::MatrixXd G, Gz;
  Eigen::VectorXd glo, ghi, gv;
  std::vector<int> gid;
  std::vector<int> pos_of_id;
  int nh = 0;

  // Level rows, reduced: equality (weighted) and inequality (unweighted).
  Eigen::MatrixXd De, Cz, F, Tq;
  Eigen::VectorXd te, cv, cl, cu, cw;
  std::vector<int> eq_row, in_row;
  std::vector<signed char> soft;  // per inequality row of the level: 0 free, +1 upper, -1 lower

  // Active-set workspace.
  Eigen::MatrixXd H0, H, Y, S;
  Eigen::VectorXd g0, g, z, zs, zu, p, lam, tmp, tmpk;
  std::vector<int> ws;             // working set: positions into the hard list
  std::vector<signed char> wside;  // per hard position: 0 not in working set, ±1 side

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
    for (int k = 0; k < levels; ++k) level_offset[static_cast<std::size_t>(k)] = off, off += l.rows(k);
    const int mh = n + total;
    const int m = std::max(1, l.max_rows());
    Z.resize(n, n);
    x.resize(n);
    x_prev.resize(n);
    G.resize(mh, n);
    Gz.resize(mh, n);
    glo.resize(mh);
    ghi.resize(mh);
    gv.resize(mh);
    gid.resize(static_cast<std::size_t>(mh));
    pos_of_id.assign(static_cast<std::size_t>(mh), -1);
    De.resize(m, n);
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
    p.resize(n);
    lam.resize(n);
    tmp.resize(n);
    tmpk.resize(n);
    ws.resize(static_cast<std::size_t>(n));
    wside.assign(static_cast<std::size_t>(mh), 0);
    warm_ids.assign(static_cast<std::size_t>(levels), std::vector<int>(static_cast<std::size_t>(n)));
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
  bool kkt_holds(int r, int nw, int ni) noexcept;
  int solve_level(int k, int r, int ni, Status& status) noexcept;
  double hard_value(int h, int r, const Eigen::VectorXd& at) const noexcept {
    return gv[h] + Gz.row(h).head(r).dot(at.head(r));
  }
  double ineq_value(int i, int r, const Eigen::VectorXd& at) const noexcept {
    return cv[i] + Cz.row(i).head(r).dot(at.head(r));
  }
  int ws_count = 0;
  int max_it = 0;
};

// Equality-constrained QP with the current working set and soft rows:
//   min ½ zᵀ H z + gᵀ z  s.t. Gz_w z = bound − gv (w in working set).
// zs, lam (per working-set slot) out.
HqpSolver::Impl::Eqp HqpSolver::Impl::solve_eqp(int r, int nw, int ni) noexcept {
  // Factor of the level's Hessian from the base (regularisation and equality rows) plus the soft
  // rows, by Givens rotations: H = L Lᵀ, zu = L⁻ᵀ c the unconstrained minimiser.
  auto Hm = H.topLeftCorner(r, r);
  Hm = H0.topLeftCorner(r, r);
  zu.head(r) = g0.head(r);
  for (int i = 0; i < ni; ++i) {
    const signed char s = soft[static_cast<std::size_t>(i)];
    if (s == 0) continue;
    const double sw = std::sqrt(cw[i]);
    const double target = s > 0 ? cu[i] : cl[i];
    tmpk.head(r) = sw * Cz.row(i).head(r).transpose();
    dense::givens_add_row(Hm, zu.head(r), tmpk.head(r), sw * (target - cv[i]));
  }
  dense::solve_lower_transpose(Hm, zu.head(r));
  if (nw == 0) {
    zs.head(r) = zu.head(r);
    return Eqp::Ok;
  }
  // Y = L⁻¹ Gwᵀ (r x nw), S = Yᵀ Y, λ = S⁻¹ (Gw zu − h), zs = zu − H⁻¹ Gwᵀ λ.
  for (int a = 0; a < nw; ++a) {
    const int h = ws[static_cast<std::size_t>(a)];
    Y.col(a).head(r) = Gz.row(h).head(r).transpose();
    dense::solve_lower(Hm, Y.col(a).head(r));
    const double bound = wside[static_cast<std::size_t>(h)] > 0 ? ghi[h] : glo[h];
    lam[a] = Gz.row(h).head(r).dot(zu.head(r)) - (bound - gv[h]);
  }
  auto Sm = S.topLeftCorner(nw, nw);
  Sm.noalias() = Y.topLeftCorner(r, nw).transpose() * Y.topLeftCorner(r, nw);
  if (!dense::cholesky(Sm)) return Eqp::Singular;
  dense::solve_lower(Sm, lam.head(nw));
  dense::solve_lower_transpose(Sm, lam.head(nw));
  tmp.head(r).noalias() = Y.topLeftCorner(r, nw) * lam.head(nw);
  dense::solve_lower_transpose(Hm, tmp.head(r));
  zs.head(r) = zu.head(r) - tmp.head(r);
  return Eqp::Ok;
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
    if (s == 0 && (v < cl[i] - detail::at_tol(cl[i]) || v > cu[i] + detail::at_tol(cu[i]))) return false;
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
    if (solve_eqp(r, ws_count, ni) == Eqp::Ok && kkt_holds(r, ws_count, ni)) {
      z.head(r) = zs.head(r);
      return it;
    }
    for (int a = 0; a < ws_count; ++a) wside[static_cast<std::size_t>(ws[static_cast<std::size_t>(a)])] = 0;
  }
  // Cold start at z = 0 (feasible: x satisfies every hard constraint).
  ws_count = 0;
  z.head(r).setZero();
  for (int i = 0; i < ni; ++i) {
    const double v = cv[i];
    soft[static_cast<std::size_t>(i)] =
        v > cu[i] + detail::at_tol(cu[i]) ? 1 : (v < cl[i] - detail::at_tol(cl[i]) ? -1 : 0);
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
      for (int h = 0; h < nh; ++h) {
        if (wside[static_cast<std::size_t>(h)] != 0) continue;
        const double s = Gz.row(h).head(r).dot(p.head(r));
        if (std::abs(s) <= 1e-14 * pn) continue;
        const double v = hard_value(h, r, z);
        const double a = s > 0 ? (ghi[h] - v) / s : (glo[h] - v) / s;
        if (a < alpha) alpha = a, block = h, block_hard = true, block_side = s > 0 ? 1 : -1;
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
    G.row(nh).setZero();
    G(nh, j) = 1.0;
    glo[nh] = problem.qdot_min[j];
    ghi[nh] = problem.qdot_max[j];
    gid[static_cast<std::size_t>(nh)] = j;
    ++nh;
  }
  Z.setIdentity();
  const bool uniform_wq = (problem.joint_weight.array() == problem.joint_weight[0]).all();
  int r = n;
  bool z_identity = true;

  for (int k = 0; k < levels; ++k) {
    const Level& l = problem.level(k);
    const auto ku = static_cast<std::size_t>(k);
    LevelReport& rep = report.levels[ku];
    rep.dof_available = r;
    rep.damping = std::sqrt(mu2);
    rep.iterations = 0;
    rep.code = StatusCode::Ok;
    rep.bound_multiplier.setZero();
    rep.row_multiplier.setZero();
    rep.residual_norm_before = detail::level_residual_norm(l, x);
    x_prev = x;

    // This level's rows, reduced to Z coordinates.
    int me = 0, ni = 0;
    for (int i = 0; i < static_cast<int>(l.A.rows()); ++i) {
      if (!detail::row_on(l, i) || l.weight[i] == 0.0) continue;
      const double sw = std::sqrt(l.weight[i]);
      if (detail::is_ineq(l, i)) {
        if (!std::isfinite(l.lower[i]) && !std::isfinite(l.upper[i])) continue;
        in_row[static_cast<std::size_t>(ni)] = i;
        if (z_identity)
          Cz.row(ni) = l.A.row(i);
        else
          Cz.row(ni).head(r).noalias() = l.A.row(i) * Z.leftCols(r);
        cv[ni] = l.A.row(i).dot(x);
        cl[ni] = l.lower[i];
        cu[ni] = l.upper[i];
        cw[ni] = l.weight[i];
        ++ni;
      } else {
        eq_row[static_cast<std::size_t>(me)] = i;
        if (z_identity)
          De.row(me) = sw * l.A.row(i);
        else
          De.row(me).head(r).noalias() = sw * (l.A.row(i) * Z.leftCols(r));
        te[me] = sw * (l.ydot[i] - l.A.row(i).dot(x));
        ++me;
      }
    }

    bool level_has_rows = me + ni > 0;
    if (level_has_rows && r > 0) {
      // Hard constraints in Z coordinates, and where each id sits now.
      for (int h = 0; h < nh; ++h) {
        const int id = gid[static_cast<std::size_t>(h)];
        if (z_identity)
          Gz.row(h) = G.row(h);
        else if (id < n)
          Gz.row(h).head(r) = Z.row(id).head(r);
        else
          Gz.row(h).head(r).noalias() = G.row(h) * Z.leftCols(r);
        gv[h] = id < n ? x[id] : G.row(h).dot(x);
        pos_of_id[static_cast<std::size_t>(id)] = h;
      }
      // Base factor: L0 L0ᵀ = μ² ZᵀWqZ, then the equality rows by Givens (H0 = L, g0 = c).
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
      for (int a = 0; a < me; ++a) {
        tmpk.head(r) = De.row(a).head(r).transpose();
        dense::givens_add_row(H0m, g0.head(r), tmpk.head(r), te[a]);
      }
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
        warm_sides[ku][static_cast<std::size_t>(warm_count[ku])] = wside[static_cast<std::size_t>(h)];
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
      for (int h = 0; h < nh; ++h) pos_of_id[static_cast<std::size_t>(gid[static_cast<std::size_t>(h)])] = -1;
      if (z_identity)
        x += z.head(n);
      else
        x.noalias() += Z.leftCols(r) * z.head(r);
      // Keep the hard bounds exact against rounding.
      for (int j = 0; j < n; ++j) x[j] = std::clamp(x[j], problem.qdot_min[j], problem.qdot_max[j]);
    }
    rep.qdot = x;

    // The rows this level fixes for the ones below: equality rows, violated inequality rows.
    // Satisfied inequality rows become hard constraints.
    int mf = 0;
    bool violated = false;  // beyond what the damping explains
    for (int a = 0; a < me; ++a) F.row(mf++) = l.A.row(eq_row[static_cast<std::size_t>(a)]);
    for (int a = 0; a < ni; ++a) {
      const int i = in_row[static_cast<std::size_t>(a)];
      const double v = l.A.row(i).dot(x);
      if (v < l.lower[i] - detail::at_tol(l.lower[i]) || v > l.upper[i] + detail::at_tol(l.upper[i])) {
        F.row(mf++) = l.A.row(i);
        const double b = v < l.lower[i] ? l.lower[i] : l.upper[i];
        if (std::abs(v - b) > options.feasibility_tolerance * (1.0 + std::abs(b))) violated = true;
      } else {
        G.row(nh) = l.A.row(i);
        glo[nh] = l.lower[i];
        ghi[nh] = l.upper[i];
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
      if (z_identity)
        T = F.topRows(mf).transpose();
      else
        T.noalias() = Z.leftCols(r).transpose() * F.topRows(mf).transpose();
      const int rank = dense::pivoted_qr_nullspace(T, Z.leftCols(r), options.rank_threshold);
      for (int c = 0; c + rank < r; ++c) Z.col(c) = Z.col(c + rank);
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
