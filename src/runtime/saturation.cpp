// The command's limits (saturation.hpp). Uniformly scaling the whole command into the limits,
// as the engine did before, lets one joint with a large command slow every other joint to
// nothing (issue 21: commands of 1e-14 rad/s while one joint pressed into its limit); here a
// joint outside its box is fixed at the bound and the others are solved for again, so the
// joints inside their boxes keep doing what the tasks ask. Allocates nothing (sized at deploy).
#include "engine_impl.hpp"

namespace itasc::runtime {

namespace {

// The fastest velocity towards a limit d ahead (d > 0) from which slowing down by h per period
// of dt stops at the limit. Braking from v by h per period covers (v² / h + v) dt / 2 when v is
// a multiple of h, up to h dt / 8 more when it is not; so v² / h + v = 2 (d - h dt / 8) / dt.
// From there the bound one period later is exactly v - h, and a joint braking at its
// acceleration limit ends on its position limit, never beyond (close to it, within one period,
// d / dt). At or beyond the limit (d <= 0): back inside in one period. Infinite without that
// limit.
double approach(double d, double h, double dt) noexcept {
  if (!std::isfinite(d)) return d;
  const double c = d - h * dt / 8.0;
  if (c <= 0.0 || !(h > 0.0)) return d / dt;
  return std::min(d / dt, 0.5 * h * (std::sqrt(1.0 + 8.0 * c / (h * dt)) - 1.0));
}

// A joint's box for this cycle, physical units: the velocity limit, the position limit (reached
// braking at the acceleration limit: the built-in simulation clamps beyond it, a real robot
// faults), and the acceleration limit around the last command. Where the acceleration box and
// the others leave nothing, the acceleration wins, as in set_bounds(): the command never jumps.
void make_box(const Deployment& dep, Data& data) noexcept {
  Saturation& s = data.saturation;
  constexpr double inside = 1.0 - 1e-12;  // stay within the limits after rounding
  for (int i = 0; i < dep.n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double v = dep.vmax[k] * inside;
    double lo = -v, hi = v;
    BoxBound lk = BoxBound::Velocity, hk = BoxBound::Velocity;
    const double q = data.q[k];
    const double h = dep.amax[k] * dep.period;
    const double hi_p = approach(dep.upper[k] - q, h, dep.period);
    const double lo_p = -approach(q - dep.lower[k], h, dep.period);
    if (std::isfinite(hi_p) && hi_p < hi) {
      hi = std::max(hi_p, -v);
      hk = BoxBound::Position;
    }
    if (std::isfinite(lo_p) && lo_p > lo) {
      lo = std::min(lo_p, v);
      lk = BoxBound::Position;
    }
    if (lo > hi) lo = hi = 0.5 * (lo + hi);  // a joint outside its range: stay
    const double reach = dep.amax[k] * dep.period * inside;
    const double a_lo = data.qdot_prev[i] - reach, a_hi = data.qdot_prev[i] + reach;
    if (a_hi < lo) {
      lo = hi = a_hi;
      lk = hk = BoxBound::Acceleration;
    } else if (a_lo > hi) {
      lo = hi = a_lo;
      lk = hk = BoxBound::Acceleration;
    } else {
      if (a_lo > lo) lo = a_lo, lk = BoxBound::Acceleration;
      if (a_hi < hi) hi = a_hi, hk = BoxBound::Acceleration;
    }
    s.lo[i] = lo;
    s.hi[i] = hi;
    s.lo_kind[k] = lk;
    s.hi_kind[k] = hk;
  }
}

// Fixes every free joint whose command is outside its box (beyond rounding) at the bound it
// crossed; the number fixed now. The first call records the joint that crossed the most.
int fix_outside(const Deployment& dep, Data& data, bool first) noexcept {
  Saturation& s = data.saturation;
  int added = 0;
  double worst = 0.0;
  for (int i = 0; i < dep.n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (s.fixed[k]) continue;
    const double c = data.qdot_cmd[i];
    const double tol_hi = 1e-9 * (1.0 + std::abs(s.hi[i])),
                 tol_lo = 1e-9 * (1.0 + std::abs(s.lo[i]));
    double over = 0.0;
    if (c > s.hi[i] + tol_hi) {
      over = c - s.hi[i];
      s.value[i] = s.hi[i];
      if (first && over > worst) s.worst_kind = s.hi_kind[k];
    } else if (c < s.lo[i] - tol_lo) {
      over = s.lo[i] - c;
      s.value[i] = s.lo[i];
      if (first && over > worst) s.worst_kind = s.lo_kind[k];
    } else {
      continue;
    }
    if (first && over > worst) {
      worst = over;
      s.worst = i;
    }
    s.fixed[k] = 1;
    ++added;
  }
  s.fixed_count += added;
  return added;
}

// The problem with the fixed joints' contributions moved to the right-hand sides and their
// columns removed. A row left with nothing to move (a joint-space row of a fixed joint) is
// switched off: kept, it would count as a singular direction of its level and damp the rest.
void make_work_problem(const Deployment& dep, Data& data) noexcept {
  Saturation& s = data.saturation;
  const solver::Problem& p = *data.problem;
  solver::Problem& w = *s.work;
  for (int k = 0; k < p.levels(); ++k) {
    const solver::PriorityLevel& from = p.level(k);
    solver::PriorityLevel& to = w.level(k);
    to.A = from.A;
    to.ydot = from.ydot;
    to.lower = from.lower;
    to.upper = from.upper;
    to.weight = from.weight;
    std::copy(from.kind.begin(), from.kind.end(), to.kind.begin());
    std::copy(from.active.begin(), from.active.end(), to.active.begin());
    for (Eigen::Index r = 0; r < to.A.rows(); ++r) {
      if (to.active[static_cast<std::size_t>(r)] == 0) continue;
      double moved = 0.0;  // A(r, fixed) * value, solver units
      bool had = false, free = false;
      for (int j = 0; j < dep.n; ++j) {
        const double a = to.A(r, j);
        if (a == 0.0) continue;
        if (s.fixed[static_cast<std::size_t>(j)]) {
          moved += a * (s.value[j] / dep.joint_scale[j]);
          had = true;
        } else {
          free = true;
        }
      }
      if (!had) continue;
      to.ydot[r] -= moved;
      to.lower[r] -= moved;
      to.upper[r] -= moved;
      if (!free) to.active[static_cast<std::size_t>(r)] = 0;
    }
    for (int j = 0; j < dep.n; ++j) {
      if (s.fixed[static_cast<std::size_t>(j)]) to.A.col(j).setZero();
    }
  }
  w.joint_weight = p.joint_weight;
  w.qdot_min = p.qdot_min;
  w.qdot_max = p.qdot_max;
  for (int j = 0; j < dep.n; ++j) {
    if (s.fixed[static_cast<std::size_t>(j)]) w.qdot_min[j] = w.qdot_max[j] = 0.0;
  }
}

}  // namespace

void blend_command(const Deployment& dep, Data& data) noexcept {
  Saturation& s = data.saturation;
  (void)dep;
  if (s.blend_pending >= 0.0) {
    // A change during a blend restarts it from the command as it is, for at least the rest of
    // the one under way: no step either way.
    const double rest = s.blend_duration > 0.0 ? s.blend_start + s.blend_duration - data.time : 0.0;
    const double t = std::max(s.blend_pending, rest);
    s.blend_pending = -1.0;
    s.blend_duration = 0.0;
    if (t > 0.0) {
      s.blend_offset = data.qdot_prev - data.qdot_cmd;
      s.blend_start = data.time;
      s.blend_duration = t;
    }
  }
  s.blend_factor = 0.0;
  if (!(s.blend_duration > 0.0)) return;
  const double x = (data.time - s.blend_start) / s.blend_duration;
  if (x >= 1.0) {
    s.blend_duration = 0.0;
    return;
  }
  s.blend_factor = 1.0 - x * x * (3.0 - 2.0 * x);
  data.qdot_cmd += s.blend_factor * s.blend_offset;
}

Status limit_command(const Deployment& dep, Data& data) noexcept {
  Saturation& s = data.saturation;
  make_box(dep, data);
  std::fill(s.fixed.begin(), s.fixed.end(), 0);
  s.fixed_count = s.resolves = 0;
  s.worst = -1;
  // Each round fixes at least one more joint, so at most n rounds; usually one or two.
  for (bool first = true; fix_outside(dep, data, first) > 0 && s.fixed_count < dep.n;
       first = false) {
    make_work_problem(dep, data);
    const solver::Status st = data.solver->solve(*s.work, s.trial);
    ++s.resolves;
    data.qdot_cmd = s.trial.cwiseProduct(dep.joint_scale);
    if (s.blend_factor > 0.0) data.qdot_cmd += s.blend_factor * s.blend_offset;
    if (st.code == solver::StatusCode::InvalidInput ||
        st.code == solver::StatusCode::NotSupported || !data.qdot_cmd.allFinite()) {
      return solver_fault(dep, data, st);
    }
    for (int j = 0; j < dep.n; ++j) {
      if (s.fixed[static_cast<std::size_t>(j)]) data.qdot_cmd[j] = s.value[j];
    }
  }
  // Within the box (what is left is rounding, or every joint fixed).
  for (int i = 0; i < dep.n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    data.qdot_cmd[i] = s.fixed[k] ? s.value[i] : std::clamp(data.qdot_cmd[i], s.lo[i], s.hi[i]);
  }
  int velocity_joint = -1, acceleration_joint = -1;
  if (s.worst >= 0 && s.worst_kind == BoxBound::Velocity) velocity_joint = s.worst;
  if (s.worst >= 0 && s.worst_kind == BoxBound::Acceleration) acceleration_joint = s.worst;
  find_limit(dep, data, velocity_joint, acceleration_joint);
  return {};
}

}  // namespace itasc::runtime
