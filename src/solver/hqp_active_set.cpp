// One level of the HQP cascade (see hqp_impl.hpp): the primal active-set loop, its
// equality-constrained QPs by the range-space method (or a pinned solve when the working set
// fixes z), the KKT test of a warm start, and the row classification of the distance terms.
#include <algorithm>
#include <cmath>

#include "hqp_impl.hpp"

namespace itasc::solver {

// Equality-constrained QP with the current working set and soft rows:
//   min ½ zᵀ H z + gᵀ z  s.t. Gt_wᵀ z = bound − gv (w in working set).
// zs, lam (per working-set slot) out.
HqpSolver::Impl::Eqp HqpSolver::Impl::solve_eqp(int r, int nw, int ni) noexcept {
  // Factor of the level's Hessian from the base (regularisation and equality rows) plus the soft
  // rows, by Givens rotations: H = L Lᵀ, zu = L⁻ᵀ c the unconstrained minimiser. Without soft
  // rows it is the base factor itself, and its zu is the same for every iteration of the level.
  bool any_soft = false;
  for (int i = 0; i < ni && !any_soft; ++i) any_soft = soft[static_cast<std::size_t>(i)] != 0;
  const Eigen::Index ld = H.outerStride();
  if (!any_soft) {
    Lf = H0.data();
    Ld = dinv0.data();
    if (!zu0_valid) {
      zu0.head(r) = g0.head(r);
      dense::diag_inverse(Lf, ld, r, dinv0.data());
      dense::ltsolve(Lf, ld, r, dinv0.data(), zu0.data());
      zu0_valid = true;
    }
    zu.head(r) = zu0.head(r);
  } else {
    auto Hm = H.topLeftCorner(r, r);
    for (int c = 0; c < r; ++c) Hm.col(c).tail(r - c) = H0.col(c).segment(c, r - c);
    zu.head(r) = g0.head(r);
    for (int i = 0; i < ni; ++i) {
      const signed char s = soft[static_cast<std::size_t>(i)];
      if (s == 0) continue;
      const double sw = std::sqrt(cw[i]);
      const double target = s > 0 ? cu[i] : cl[i];
      tmpk.head(r) = sw * Cz.row(i).head(r).transpose();
      dense::givens_add_row(Hm, zu.head(r), tmpk.head(r), sw * (target - cv[i]));
    }
    Lf = H.data();
    Ld = dinv.data();
    dense::diag_inverse(Lf, ld, r, dinv.data());
    dense::ltsolve(Lf, ld, r, dinv.data(), zu.data());
  }
  if (nw == 0) {
    zs.head(r) = zu.head(r);
    return Eqp::Ok;
  }
  if (nw == r) return solve_pinned(r) ? Eqp::Ok : Eqp::Singular;
  // Y = L⁻¹ Gwᵀ (r x nw), S = Yᵀ Y, λ = S⁻¹ (Gw zu − h), zs = zu − H⁻¹ Gwᵀ λ.
  const Eigen::Index ldy = Y.outerStride(), lds = S.outerStride();
  double* const yp = Y.data();
  double* const sp = S.data();
  double* __restrict lm = lam.data();
  double* __restrict tv = tmp.data();
  double* __restrict tk = tmpk.data();
  const double* __restrict zup = zu.data();
  // Without soft rows L is the level's base factor: a hard row's L⁻¹ g is kept for the level's
  // later iterations (a constraint leaves and enters the working set again, or stays).
  for (int a = 0; a < nw; ++a) {
    const int h = ws[static_cast<std::size_t>(a)];
    const auto hu = static_cast<std::size_t>(h);
    double* ya = any_soft ? yp + a * ldy : Yc.col(h).data();
    if (any_soft || !yc_valid[hu]) {
      const double* __restrict gh = Gt.col(h).data();
      for (int j = 0; j < r; ++j) ya[j] = gh[j];
      dense::lsolve(Lf, ld, r, Ld, ya);
      if (!any_soft) {
        double* __restrict wh = Wc.col(h).data();
        for (int j = 0; j < r; ++j) wh[j] = ya[j];
        dense::ltsolve(Lf, ld, r, Ld, wh);
        yc_valid[hu] = 1;
      }
    }
    ycol[static_cast<std::size_t>(a)] = ya;
    const double bound = wside[static_cast<std::size_t>(h)] > 0 ? ghi[h] : glo[h];
    lm[a] = gdot(h, zup, r) - (bound - gv[h]);
  }
  for (int a = 0; a < nw; ++a)
    for (int b = a; b < nw; ++b)
      sp[a * lds + b] =
          dense::dotp(ycol[static_cast<std::size_t>(a)], ycol[static_cast<std::size_t>(b)], r);
  auto Sm = S.topLeftCorner(nw, nw);
  if (!dense::cholesky(Sm)) return Eqp::Singular;
  dense::diag_inverse(sp, lds, nw, sinv.data());
  dense::lsolve(sp, lds, nw, sinv.data(), lm);
  dense::ltsolve(sp, lds, nw, sinv.data(), lm);
  hinv_gw(r, nw, any_soft, lm, tv);
  double* __restrict zsp = zs.data();
  for (int j = 0; j < r; ++j) zsp[j] = zup[j] - tv[j];
  // One step of iterative refinement on the working constraints: the damping makes H
  // ill-conditioned (cond ~ |A|² / damping²) and the range-space solve meets them only to
  // ~cond·eps; a working row a few 1e-9 off its bound would break the hard bounds' promise.
  // Skipped when they already hold to 1e-13.
  bool accurate = true;
  for (int a = 0; a < nw; ++a) {
    const int h = ws[static_cast<std::size_t>(a)];
    const double rhs = (wside[static_cast<std::size_t>(h)] > 0 ? ghi[h] : glo[h]) - gv[h];
    tk[a] = gdot(h, zsp, r) - rhs;
    accurate = accurate && std::abs(tk[a]) <= 1e-13 * (1.0 + std::abs(rhs));
  }
  if (accurate) return Eqp::Ok;
  dense::lsolve(sp, lds, nw, sinv.data(), tk);
  dense::ltsolve(sp, lds, nw, sinv.data(), tk);
  for (int a = 0; a < nw; ++a) lm[a] += tk[a];
  hinv_gw(r, nw, any_soft, tk, tv);
  for (int j = 0; j < r; ++j) zsp[j] -= tv[j];
  return Eqp::Ok;
}

// out = H⁻¹ Gwᵀ v = L⁻ᵀ Y v; without soft rows from the kept columns H⁻¹ g of the working set.
void HqpSolver::Impl::hinv_gw(int r, int nw, bool any_soft, const double* v,
                              double* __restrict out) noexcept {
  for (int j = 0; j < r; ++j) out[j] = 0.0;
  for (int a = 0; a < nw; ++a) {
    const double* __restrict ya = any_soft ? ycol[static_cast<std::size_t>(a)]
                                           : Wc.col(ws[static_cast<std::size_t>(a)]).data();
    const double va = v[a];
    for (int j = 0; j < r; ++j) out[j] += ya[j] * va;
  }
  if (any_soft) dense::ltsolve(Lf, H.outerStride(), r, Ld, out);
}

// The working set pins z (r constraints in r dimensions): z solves Gw z = h directly and
// λ solves Gwᵀ λ = −H (z − zu), by LU with partial pivoting of Gw in S. The range-space formulas
// would go through S = Gw H⁻¹ Gwᵀ, whose condition is cond(Gw)² cond(H): a lower level pinned by
// bounds that a higher level pressed against (their normals nearly dependent in the null space
// it leaves, to ~damping²) then meets them only to ~1e-6.
bool HqpSolver::Impl::solve_pinned(int r) noexcept {
  auto M = S.topLeftCorner(r, r);
  for (int a = 0; a < r; ++a) {
    const int h = ws[static_cast<std::size_t>(a)];
    M.row(a) = Gt.col(h).head(r).transpose();
    zs[a] = (wside[static_cast<std::size_t>(h)] > 0 ? ghi[h] : glo[h]) - gv[h];
  }
  // P M = L U, L unit lower, U upper, both in M; perm[a] = the row of M now at a.
  for (int a = 0; a < r; ++a) perm[static_cast<std::size_t>(a)] = a;
  for (int c = 0; c < r; ++c) {
    Eigen::Index piv;
    const double big = M.col(c).tail(r - c).cwiseAbs().maxCoeff(&piv);
    if (!(big > 0.0)) return false;
    piv += c;
    if (piv != c) {
      M.row(c).swap(M.row(piv));
      std::swap(perm[static_cast<std::size_t>(c)], perm[static_cast<std::size_t>(piv)]);
    }
    for (int i = c + 1; i < r; ++i) {
      const double f = M(i, c) /= M(c, c);
      if (f != 0.0) M.row(i).tail(r - c - 1) -= f * M.row(c).tail(r - c - 1);
    }
  }
  // z: L U z = P h.
  for (int a = 0; a < r; ++a) tmp[a] = zs[perm[static_cast<std::size_t>(a)]];
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < i; ++j) tmp[i] -= M(i, j) * tmp[j];
  for (int i = r - 1; i >= 0; --i) {
    for (int j = i + 1; j < r; ++j) tmp[i] -= M(i, j) * tmp[j];
    tmp[i] /= M(i, i);
  }
  zs.head(r) = tmp.head(r);
  // −H (z − zu) = −L Lᵀ (z − zu), with the factor of solve_eqp (Lf).
  const Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>> Hm(Lf, r, r,
                                                                      Eigen::OuterStride<>(n));
  tmpk.head(r) = zs.head(r) - zu.head(r);
  for (int i = 0; i < r; ++i) tmp[i] = Hm.col(i).tail(r - i).dot(tmpk.segment(i, r - i));
  for (int i = r - 1; i >= 0; --i) {
    double v = 0.0;
    for (int j = 0; j <= i; ++j) v += Hm(i, j) * tmp[j];
    tmpk[i] = -v;
  }
  // λ: Mᵀ λ = Uᵀ Lᵀ P λ = tmpk.
  for (int i = 0; i < r; ++i) {
    for (int j = 0; j < i; ++j) tmpk[i] -= M(j, i) * tmpk[j];
    tmpk[i] /= M(i, i);
  }
  for (int i = r - 1; i >= 0; --i)
    for (int j = i + 1; j < r; ++j) tmpk[i] -= M(j, i) * tmpk[j];
  for (int a = 0; a < r; ++a) lam[perm[static_cast<std::size_t>(a)]] = tmpk[a];
  return true;
}

// Whether hard row h (in Z coordinates) lies in the span of the working set's rows, relative to
// rank_threshold. Modified Gram-Schmidt, twice, in the scratch Y (free between EQP solves).
bool HqpSolver::Impl::depends_on_working_set(int h, int r) noexcept {
  // Unit normals (q̇ bounds while Z = I) are orthonormal: dependent only on the same one.
  if (const int u = unit[static_cast<std::size_t>(h)]; u >= 0) {
    bool all_unit = true, same = false;
    for (int a = 0; a < ws_count; ++a) {
      const int ua = unit[static_cast<std::size_t>(ws[static_cast<std::size_t>(a)])];
      all_unit = all_unit && ua >= 0;
      same = same || ua == u;
    }
    if (all_unit) return same;
  }
  auto Q = Y.topLeftCorner(r, ws_count + 1);
  int q = 0;
  for (int a = 0; a <= ws_count; ++a) {
    const int row = a < ws_count ? ws[static_cast<std::size_t>(a)] : h;
    Q.col(q) = Gt.col(row).head(r);
    const double n0 = Q.col(q).norm();
    for (int pass = 0; pass < 2; ++pass)
      for (int b = 0; b < q; ++b) Q.col(q) -= Q.col(b).dot(Q.col(q)) * Q.col(b);
    const double n1 = Q.col(q).norm();
    if (a == ws_count) return n1 <= options.rank_threshold * n0;
    if (n1 > 0.0) Q.col(q++) /= n1;
  }
  return false;
}

// Whether every hard constraint holds at `at` (to the tolerance of an active bound).
bool HqpSolver::Impl::hard_feasible(int r, const Eigen::VectorXd& at) const noexcept {
  for (int h = 0; h < nh; ++h) {
    const double v = hard_value(h, r, at);
    if (v < glo[h] - detail::at_tol(glo[h]) || v > ghi[h] + detail::at_tol(ghi[h])) return false;
  }
  return true;
}

// Soft or free, as the level's inequality rows are at `at`: outside a bound, its distance is in
// the objective.
void HqpSolver::Impl::classify_rows(int r, int ni, const Eigen::VectorXd& at) noexcept {
  for (int i = 0; i < ni; ++i) {
    const double v = ineq_value(i, r, at);
    soft[static_cast<std::size_t>(i)] =
        v > cu[i] + detail::at_tol(cu[i]) ? 1 : (v < cl[i] - detail::at_tol(cl[i]) ? -1 : 0);
  }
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
    if (s == 0 && (v < cl[i] - detail::at_tol(cl[i]) || v > cu[i] + detail::at_tol(cu[i])))
      return false;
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
  bool resume = false;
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
    std::fill(hdep.begin(), hdep.begin() + nh, 0);
    bool eqp_ok = solve_eqp(r, ws_count, ni) == Eqp::Ok;
    if (eqp_ok && kkt_holds(r, ws_count, ni)) {
      z.head(r) = zs.head(r);
      return it;
    }
    // The problem moved since the last cycle: a constraint the warm solution violates has usually
    // just become active. The most violated one joins the working set (unless it depends on it)
    // and the equality-constrained QP is solved again. (Once: more rounds do not pay when the
    // problem jumped.)
    if (eqp_ok && ws_count < r) {
      int worst = -1;
      double worst_v = 0.0;
      signed char worst_side = 0;
      for (int h = 0; h < nh; ++h) {
        if (wside[static_cast<std::size_t>(h)] != 0) continue;
        const double v = hard_value(h, r, zs);
        const double below = glo[h] - detail::at_tol(glo[h]) - v,
                     above = v - ghi[h] - detail::at_tol(ghi[h]);
        if (below > worst_v) worst_v = below, worst = h, worst_side = -1;
        if (above > worst_v) worst_v = above, worst = h, worst_side = 1;
      }
      if (worst >= 0 && !depends_on_working_set(worst, r)) {
        wside[static_cast<std::size_t>(worst)] = worst_side;
        ws[static_cast<std::size_t>(ws_count++)] = worst;
        ++it;
        eqp_ok = solve_eqp(r, ws_count, ni) == Eqp::Ok;
      }
    }
    if (eqp_ok) {
      z.head(r) = zs.head(r);
      if (kkt_holds(r, ws_count, ni)) return it;
      // Not optimal, but if the hard constraints hold there it is a valid primal iterate (its
      // working constraints are at their bounds): the active-set loop resumes from it instead of
      // starting over from z = 0.
      resume = hard_feasible(r, z);
    }
    if (!eqp_ok) {
      for (int a = 0; a < ws_count; ++a)
        wside[static_cast<std::size_t>(ws[static_cast<std::size_t>(a)])] = 0;
    } else if (!resume) {
      // Otherwise from z = 0 (feasible), keeping the working constraints that are active there and
      // the soft rows: the walk from z = 0 then mostly re-enters what the last cycle had.
      z.head(r).setZero();
      int kept = 0;
      for (int a = 0; a < ws_count; ++a) {
        const int h = ws[static_cast<std::size_t>(a)];
        const double bound = wside[static_cast<std::size_t>(h)] > 0 ? ghi[h] : glo[h];
        if (std::abs(gv[h] - bound) <= detail::at_tol(bound))
          ws[static_cast<std::size_t>(kept++)] = h;
        else
          wside[static_cast<std::size_t>(h)] = 0;
      }
      ws_count = kept;
      // A soft row inside its bounds stays soft (like a working constraint with a wrong-signed
      // multiplier, it leaves at the next minimiser if it must): the first step then heads for
      // the last cycle's optimum.
      for (int i = 0; i < ni; ++i) {
        const double v = cv[i];
        signed char& sf = soft[static_cast<std::size_t>(i)];
        if (v > cu[i] + detail::at_tol(cu[i]))
          sf = 1;
        else if (v < cl[i] - detail::at_tol(cl[i]))
          sf = -1;
      }
      resume = true;
    } else {
      classify_rows(r, ni, z);
    }
  }
  if (!resume) {
    // Cold start at z = 0 (feasible: x satisfies every hard constraint).
    ws_count = 0;
    std::fill(hdep.begin(), hdep.begin() + nh, 0);
    z.head(r).setZero();
    classify_rows(r, ni, z);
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
      double block_s = 0.0;
      for (;;) {
        alpha = 1.0, block = -1, block_hard = false, block_side = 0;
        for (int h = 0; h < nh; ++h) {
          if (wside[static_cast<std::size_t>(h)] != 0 || hdep[static_cast<std::size_t>(h)])
            continue;
          const double s = gdot(h, p.data(), r);
          if (std::abs(s) <= 1e-14 * pn) continue;
          const double v = hard_value(h, r, z);
          const double a = s > 0 ? (ghi[h] - v) / s : (glo[h] - v) / s;
          if (a < alpha)
            alpha = a, block = h, block_hard = true, block_side = s > 0 ? 1 : -1, block_s = s;
        }
        // A hard row in the span of the working set keeps its value along p in exact arithmetic;
        // it only seems to block by the rounding of the step (~cond(H) eps, the damping makes H
        // ill-conditioned). Such a row (e.g. a task row repeating a q̇ bound, both at the bound)
        // must not enter: the working set would turn singular and cycle.
        if (block_hard && ws_count > 0 &&
            std::abs(block_s) <= 1e-6 * Gt.col(block).head(r).norm() * p.head(r).norm() &&
            depends_on_working_set(block, r)) {
          hdep[static_cast<std::size_t>(block)] = 1;
          continue;
        }
        break;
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
    std::fill(hdep.begin(), hdep.begin() + nh, 0);  // the span shrank: dependence to re-check
    for (int a = worst; a + 1 < ws_count; ++a)
      ws[static_cast<std::size_t>(a)] = ws[static_cast<std::size_t>(a + 1)];
    --ws_count;
  }
  status = {StatusCode::MaxIterations, k, "the active-set method reached its iteration limit"};
  return it;
}

}  // namespace itasc::solver
