// The HQP cascade (see hqp_impl.hpp for the method): level by level, the rows reduced to the
// null space the levels above left, one level solved (hqp_active_set.cpp), what it reached fixed
// for the levels below; and the public HqpSolver.
#include <algorithm>
#include <cmath>

#include "hqp_impl.hpp"

namespace itasc::solver {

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
    glo[nh] = problem.qdot_min[j];
    ghi[nh] = problem.qdot_max[j];
    gid[static_cast<std::size_t>(nh)] = j;
    ++nh;
  }
  const int nb = nh;
  // Z = I from here on while z_identity holds: nothing reads Z then (every use is guarded), so it
  // is not written either.
  const bool uniform_wq = (problem.joint_weight.array() == problem.joint_weight[0]).all();
  int r = n;
  bool z_identity = true;

  for (int k = 0; k < levels; ++k) {
    const PriorityLevel& l = problem.level(k);
    const auto ku = static_cast<std::size_t>(k);
    LevelReport& rep = report.levels[ku];
    rep.dof_available = r;
    rep.damping = std::sqrt(mu2);
    rep.iterations = 0;
    rep.code = StatusCode::Ok;
    rep.bound_multiplier.setZero();
    rep.row_multiplier.setZero();

    // This level's rows at x and reduced to Z coordinates (F = A Z, in F's storage: F is only
    // filled once the level is solved): by columns of A for an arm's sizes, where a call of
    // Eigen's blocked kernels costs more than the arithmetic; by those kernels beyond.
    const int m = static_cast<int>(l.A.rows());
    if (m * n > 128) {
      ax.head(m).noalias() = l.A * x;
      if (!z_identity && m > 0) F.topLeftCorner(m, r).noalias() = l.A * Z.leftCols(r);
    } else {
      const double* const ap = l.A.data();
      const Eigen::Index lda = l.A.outerStride();
      double* __restrict axp = ax.data();
      for (int i = 0; i < m; ++i) axp[i] = 0.0;
      for (int j = 0; j < n; ++j) {
        const double* __restrict aj = ap + j * lda;
        const double xj = x[j];
        for (int i = 0; i < m; ++i) axp[i] += aj[i] * xj;
      }
      if (!z_identity) {
        for (int c = 0; c < r; ++c) {
          double* __restrict fc = F.col(c).data();
          for (int i = 0; i < m; ++i) fc[i] = 0.0;
          for (int j = 0; j < n; ++j) {
            const double* __restrict aj = ap + j * lda;
            const double zjc = Z(j, c);
            for (int i = 0; i < m; ++i) fc[i] += aj[i] * zjc;
          }
        }
      }
    }
    int me = 0, ni = 0;
    for (int i = 0; i < m; ++i) {
      if (!detail::row_on(l, i) || l.weight[i] == 0.0) continue;
      const double sw = std::sqrt(l.weight[i]);
      if (detail::is_ineq(l, i)) {
        if (!std::isfinite(l.lower[i]) && !std::isfinite(l.upper[i])) continue;
        in_row[static_cast<std::size_t>(ni)] = i;
        if (z_identity)
          Cz.row(ni) = l.A.row(i);
        else
          Cz.row(ni).head(r) = F.row(i).head(r);
        cv[ni] = ax[i];
        cl[ni] = l.lower[i];
        cu[ni] = l.upper[i];
        cw[ni] = l.weight[i];
        ++ni;
      } else {
        eq_row[static_cast<std::size_t>(me)] = i;
        if (z_identity)
          De.row(me) = sw * l.A.row(i);
        else
          De.row(me).head(r) = sw * F.row(i).head(r);
        te[me] = sw * (l.ydot[i] - ax[i]);
        ++me;
      }
    }

    // sqrt(Σ w r²) at x from the rows just reduced (te = √w (ẏ − a x)); the rows left out have no
    // weight or no finite bound, so no residual.
    double rn = 0.0;
    for (int a = 0; a < me; ++a) rn += te[a] * te[a];
    for (int a = 0; a < ni; ++a) {
      const double o = detail::outside(cv[a], cl[a], cu[a]);
      rn += cw[a] * o * o;
    }
    rep.residual_norm_before = std::sqrt(rn);

    bool level_has_rows = me + ni > 0;
    if (level_has_rows && r > 0) {
      // Hard constraints in Z coordinates, and where each id sits now.
      // The q̇ bounds come first (nb of them), the rows of higher levels after.
      if (z_identity) {
        for (int h = 0; h < nh; ++h) {
          const int id = gid[static_cast<std::size_t>(h)];
          if (id < n) {
            Gt.col(h).setZero();
            Gt(id, h) = 1.0;
          } else {
            Gt.col(h) = G.row(h).transpose();
          }
        }
      } else if (nh > nb)
        Gt.block(0, nb, r, nh - nb).noalias() =
            Z.leftCols(r).transpose() * G.middleRows(nb, nh - nb).transpose();
      if (nh > nb) gv.segment(nb, nh - nb).noalias() = G.middleRows(nb, nh - nb) * x;
      for (int h = 0; h < nh; ++h) {
        const int id = gid[static_cast<std::size_t>(h)];
        unit[static_cast<std::size_t>(h)] = z_identity && id < n ? id : -1;
        if (id < n) {
          if (!z_identity) Gt.col(h).head(r) = Z.row(id).head(r).transpose();
          gv[h] = x[id];
        }
        pos_of_id[static_cast<std::size_t>(id)] = h;
      }
      // Base factor: L0 L0ᵀ = μ² ZᵀWqZ, then the equality rows by one Householder QR
      // (H0 = L, g0 = c).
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
      zu0_valid = false;
      std::fill(yc_valid.begin(), yc_valid.begin() + nh, 0);
      dense::householder_add_rows(H0m.data(), H0.outerStride(), r, De.data(), De.outerStride(), me,
                                  g0.data(), te.data());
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
        warm_sides[ku][static_cast<std::size_t>(warm_count[ku])] =
            wside[static_cast<std::size_t>(h)];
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
      for (int h = 0; h < nh; ++h)
        pos_of_id[static_cast<std::size_t>(gid[static_cast<std::size_t>(h)])] = -1;
      if (z_identity) {
        x += z.head(n);
      } else {
        double* __restrict xp = x.data();
        for (int c = 0; c < r; ++c) {
          const double* __restrict zc = Z.col(c).data();
          const double zv = z[c];
          for (int j = 0; j < n; ++j) xp[j] += zc[j] * zv;
        }
      }
      // Keep the hard bounds exact against rounding.
      for (int j = 0; j < n; ++j) x[j] = std::clamp(x[j], problem.qdot_min[j], problem.qdot_max[j]);
    }
    rep.qdot = x;

    // What this level keeps for the ones below. Its equality rows are fixed at the values reached
    // (the null space shrinks), and so are the inequality rows it could not satisfy (violated
    // beyond the feasibility tolerance): the level's optimum fixes their values, and their
    // normals, with the active bounds', are nearly dependent (the level's own stationarity), so
    // as hard constraints they would make the working sets below degenerate. Every other
    // inequality row becomes a hard constraint, one the damping left just outside its bound with
    // that bound relaxed to the value reached: fixing it as an equality would take away the
    // half-space inside the bound that the levels below may need. All of it holds at x, so every
    // lower level is feasible, and none can degrade this one.
    int mf = 0;
    bool violated = false;
    const bool last = k + 1 == levels;  // no level below needs the null space or the rows
    // The fixed rows: into T's columns directly while Z = I, else into F for T = (F Z)ᵀ.
    const auto fix_row = [&](int i) {
      if (z_identity)
        Tq.col(mf).head(n) = l.A.row(i).transpose();
      else
        F.row(mf) = l.A.row(i);
      ++mf;
    };
    if (!last)
      for (int a = 0; a < me; ++a) fix_row(eq_row[static_cast<std::size_t>(a)]);
    for (int a = 0; a < ni; ++a) {
      const int i = in_row[static_cast<std::size_t>(a)];
      const double v = l.A.row(i).dot(x);
      const double b = v < l.lower[i] ? l.lower[i] : l.upper[i];
      if (detail::outside(v, l.lower[i], l.upper[i]) != 0.0 &&
          std::abs(v - b) > options.feasibility_tolerance * (1.0 + std::abs(b))) {
        violated = true;
        if (!last) fix_row(i);
      } else if (!last) {
        G.row(nh) = l.A.row(i);
        glo[nh] = std::min(l.lower[i], v);
        ghi[nh] = std::max(l.upper[i], v);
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
      if (!z_identity) T.noalias() = Z.leftCols(r).transpose() * F.topRows(mf).transpose();
      const int rank = dense::nullspace_update(T, Z.leftCols(r), z_identity, options.rank_threshold,
                                               tmp, Y.topLeftCorner(r, r), S.topLeftCorner(n, r));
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
