// Stall detection (stall.hpp): per task, the lowest error since it last decreased, and how many
// of the cycles since were limited and by which joint. A task whose setpoint is final (no
// generator, or its generator finished) and whose error has not decreased for stall_time
// seconds, most of them limited, is stalled: e_stalled and e_<task>_stalled are raised once, and
// the task's view names the joint. Allocates nothing (the counters are sized at deploy).
#include "engine_impl.hpp"

namespace itasc::runtime {

std::string_view stall_limit_name(StallLimit l) noexcept {
  switch (l) {
    case StallLimit::None:
      return "not limited";
    case StallLimit::PositionLimit:
      return "at its position limit";
    case StallLimit::VelocityScaled:
      return "at its velocity limit";
    case StallLimit::AccelerationLimited:
      return "at its acceleration limit";
  }
  return "?";
}

void find_limit(const Deployment& dep, Data& data, int velocity_joint,
                int acceleration_joint) noexcept {
  StallWatch& st = data.stall;
  st.joint = -1;
  st.limit = StallLimit::None;
  if (!(dep.stall_time > 0.0)) return;
  // A joint at a position limit (inside the solver's margin when it bounds q̇) whose command does
  // not move it away: what the task asks of it goes nowhere.
  const double margin = (dep.uses_bounds ? dep.limits.margin : 0.0) + 1e-3;
  for (int i = 0; i < dep.n; ++i) {
    const double v = data.qdot_cmd[i];
    const double q = data.q[static_cast<std::size_t>(i)];
    const double lo = dep.lower[static_cast<std::size_t>(i)];
    const double hi = dep.upper[static_cast<std::size_t>(i)];
    const bool high = std::isfinite(hi) && q >= hi - margin && v >= -1e-9;
    const bool low = std::isfinite(lo) && q <= lo + margin && v <= 1e-9;
    if (high || low) {
      st.joint = i;
      st.limit = StallLimit::PositionLimit;
      break;
    }
  }
  if (st.joint < 0 && velocity_joint >= 0) {
    st.joint = velocity_joint;
    st.limit = StallLimit::VelocityScaled;
  } else if (st.joint < 0 && acceleration_joint >= 0) {
    st.joint = acceleration_joint;
    st.limit = StallLimit::AccelerationLimited;
  }
  if (st.joint >= 0) st.joint_limit[static_cast<std::size_t>(st.joint)] = st.limit;
}

void watch_progress(const Deployment& dep, Data& data) noexcept {
  if (!(dep.stall_time > 0.0)) return;
  StallWatch& st = data.stall;
  for (std::size_t ti = 0; ti < dep.tasks.size(); ++ti) {
    const Deployment::Task& dt = dep.tasks[ti];
    const Data::Task& t = data.tasks[ti];
    StallWatch::Task& w = st.tasks[ti];
    const Data::Generator* g =
        dt.generator >= 0 ? &data.generators[static_cast<std::size_t>(dt.generator)] : nullptr;
    // Watched: an active task, not converged, whose setpoint is where it is going (a moving
    // setpoint has its own progress); not the joint-limit task, which has its own setpoint.
    // (comanip) An admittance task's rest is wherever the push leaves it: final once settled.
    const bool final_setpoint =
        (g == nullptr ? !t.cc->has_own_setpoint() : g->started && g->g->finished()) &&
        t.cc->settled();
    const bool watched = t.enabled && t.weight > 0.0 && !t.converged && final_setpoint;
    const double e = t.pos_err + t.rot_err;
    const bool progress =
        !std::isfinite(w.best) ||
        e < w.best - std::max(kStallProgressAbsolute, kStallProgressRelative * w.best);
    if (!watched || progress) {
      w.best = watched ? e : std::numeric_limits<double>::infinity();
      w.since = data.time;
      w.cycles = w.limited = 0;
      std::fill(w.by_joint.begin(), w.by_joint.end(), 0);
      w.stalled = false;
      continue;
    }
    ++w.cycles;
    if (st.joint >= 0) {
      ++w.limited;
      ++w.by_joint[static_cast<std::size_t>(st.joint)];
    }
    if (w.stalled || data.time - w.since < dep.stall_time - 1e-9 || w.limited == 0 ||
        static_cast<double>(w.limited) < kStallLimitedShare * static_cast<double>(w.cycles)) {
      continue;
    }
    // Stalled: named by the joint that limited the command most often meanwhile.
    const auto most = std::max_element(w.by_joint.begin(), w.by_joint.end());
    const std::size_t j = static_cast<std::size_t>(most - w.by_joint.begin());
    w.stalled = true;
    w.last = Stall{w.since, data.time, dep.joint_names[j], st.joint_limit[j], e};
    data.queue(dep.stalled_event);
    data.queue(dt.stalled_event);
  }
}

}  // namespace itasc::runtime
