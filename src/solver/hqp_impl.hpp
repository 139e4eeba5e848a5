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
//
// This header holds the solver's state (preallocated at construction); hqp_active_set.cpp solves
// one level (the active-set loop and its equality-constrained QPs), hqp.cpp runs the cascade of
// levels and the public API. The dense kernels are in dense.hpp and hqp_kernels.hpp.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "common.hpp"
#include "dense.hpp"
#include "hqp_kernels.hpp"
#include "itasc/solver/solver.hpp"

namespace itasc::solver {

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
    return u >= 0 ? v[u] : dense::dotp(Gt.col(h).data(), v, r);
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

}  // namespace itasc::solver
