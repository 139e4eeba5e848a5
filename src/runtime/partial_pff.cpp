// itasc::CC_partial_pff: the controller and its registry entry (which coordinates it constrains
// is checked here against the task's VKC, the one thing the property checks cannot know).
#include "itasc/runtime/partial_pff.hpp"

#include <cmath>

#include "itasc/core/suggest.hpp"
#include "tracing_types.hpp"

namespace itasc::runtime {

PartialFeedForward::PartialFeedForward(std::vector<std::uint8_t> constrained,
                                       std::vector<double> k_p, std::vector<double> k_ff,
                                       std::vector<double> w)
    : constrained_(std::move(constrained)),
      k_p_(std::move(k_p)),
      k_ff_(std::move(k_ff)),
      w_(std::move(w)) {
  const std::size_t m = constrained_.size();
  k_p_.resize(m, 0.0);
  k_ff_.resize(m, 0.0);
  w_.resize(m, 0.0);
}

Status PartialFeedForward::compute(const CcInput& in, const CcOutput& out) noexcept {
  const std::size_t m = constrained_.size();
  if (in.y.size() != m || in.y_d.size() != m || in.ydot_ff.size() != m ||
      out.ydot_d.size() != m || out.error.size() != m || out.weights.size() != m) {
    return fail(StatusCode::WrongSize,
                "CC_partial_pff: outputs and setpoints differ in size");
  }
  for (std::size_t i = 0; i < m; ++i) {
    if (constrained_[i] == 0) {
      // Free: no row in the solve (weight 0), and nothing to converge on.
      out.error[i] = 0.0;
      out.ydot_d[i] = 0.0;
      out.weights[i] = 0.0;
      continue;
    }
    const double e = in.y_d[i] - in.y[i];
    out.error[i] = e;
    out.ydot_d[i] = k_ff_[i] * in.ydot_ff[i] + k_p_[i] * e;
    out.weights[i] = w_[i];
    if (!std::isfinite(out.ydot_d[i])) {
      return fail(StatusCode::NotFinite, "CC_partial_pff: desired velocity not finite",
                  static_cast<int>(i));
    }
  }
  return {};
}

namespace {

using V = ValueType;

std::string chain_text(std::span<const std::string> names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : " ") + n;
  return s;
}

// The flags of the coordinates `constrained` (names) or `indices` (1-based) select; empty after
// a diagnostic.
std::vector<std::uint8_t> selection(const Config& c, const DeployContext& ctx, Diagnostics& diags) {
  const std::size_t m = static_cast<std::size_t>(ctx.outputs);
  std::vector<std::uint8_t> flags(m, 0);
  const ConfigValue* names = c.find("constrained");
  const ConfigValue* indices = c.find("indices");
  if (names != nullptr && indices != nullptr) {
    diags.error(indices->model_path,
                "both 'constrained' and 'indices' select the feature coordinates to constrain",
                indices->where, "keep one of them (names: constrained = {\"TransX\", ...})");
    return {};
  }
  if (names == nullptr && indices == nullptr) {
    // Written, but wrongly (check_config reported it): one message is enough.
    for (const Diagnostic& d : diags.items()) {
      if (d.path.starts_with(ctx.path) &&
          (d.path.ends_with(".constrained") || d.path.ends_with(".indices"))) {
        return {};
      }
    }
    diags.error(ctx.path, "CC_partial_pff constrains no feature coordinate", ctx.where,
                "name them, e.g. config = {{constrained = {\"TransX\", \"TransY\"}}}, or give "
                "their positions in the chain: indices = {1, 2}");
    return {};
  }
  const ConfigValue& v = names != nullptr ? *names : *indices;
  const std::size_t count = names != nullptr ? v.texts.size() : v.reals.size();
  if (count == 0) {
    diags.error(v.model_path, "property '" + v.name + "' is empty: the task constrains nothing",
                v.where, "name at least one feature coordinate");
    return {};
  }
  bool ok = true;
  for (std::size_t k = 0; k < count; ++k) {
    std::size_t at = m;  // 0-based coordinate
    if (names != nullptr) {
      const std::string& n = v.texts[k];
      std::vector<std::size_t> hits;
      for (std::size_t i = 0; i < ctx.coordinates.size(); ++i) {
        if (ctx.coordinates[i] == n) hits.push_back(i);
      }
      if (hits.empty()) {
        diags.error(v.model_path,
                    "'" + n + "' is not a feature coordinate of the task's VKC (chain: " +
                        chain_text(ctx.coordinates) + ")",
                    v.where, did_you_mean(n, ctx.coordinates));
        ok = false;
        continue;
      }
      if (hits.size() > 1) {
        std::string where;
        for (std::size_t h : hits) where += (where.empty() ? "" : " and ") + std::to_string(h + 1);
        diags.error(v.model_path,
                    "'" + n + "' names feature coordinates " + where + " of the chain (" +
                        chain_text(ctx.coordinates) + ")",
                    v.where, "give their positions instead: indices = {...} (1-based)");
        ok = false;
        continue;
      }
      at = hits[0];
    } else {
      const double i = v.reals[k];
      if (i < 1 || i > static_cast<double>(m)) {
        diags.error(v.model_path,
                    "index " + std::to_string(static_cast<long long>(i)) + " is not a feature "
                    "coordinate of the task's VKC, which has " + std::to_string(m) +
                        " (1 to " + std::to_string(m) + ")",
                    v.where);
        ok = false;
        continue;
      }
      at = static_cast<std::size_t>(i) - 1;
    }
    if (flags[at] != 0) {
      diags.error(v.model_path,
                  "feature coordinate " + std::to_string(at + 1) +
                      (at < ctx.coordinates.size() ? " (" + ctx.coordinates[at] + ")" : "") +
                      " is given twice",
                  v.where);
      ok = false;
      continue;
    }
    flags[at] = 1;
  }
  if (!ok) return {};
  return flags;
}

std::vector<double> copy(std::span<const double> s) { return {s.begin(), s.end()}; }

}  // namespace

ComponentType partial_pff_type() {
  ComponentType t{
      "itasc::CC_partial_pff",
      model::ComponentKind::ConstraintController,
      "proportional control with velocity feed-forward on a chosen subset of the feature "
      "coordinates; the others are free (their rows are not in the solve)",
      {PropertySpec("constrained", V::TextArray)
           .no_default()
           .described("the feature coordinates constrained, by name (as in the VKC's chain; a "
                      "name the chain holds twice needs `indices`)"),
       PropertySpec("indices", V::IntegerArray)
           .no_default()
           .at_least(1)
           .described("the same by position in the chain (1-based), instead of `constrained`"),
       PropertySpec("Kp", V::RealArray)
           .default_to(1.0)
           .at_least(0.0)
           .sized(ArraySize::by("n_outputs"))
           .broadcasts()
           .described("proportional gain per feature coordinate (1/s; free ones ignored)"),
       PropertySpec("Kff", V::RealArray)
           .default_to(1.0)
           .at_least(0.0)
           .sized(ArraySize::by("n_outputs"))
           .broadcasts()
           .described("feed-forward gain per feature coordinate (1: the setpoint's velocity)"),
       PropertySpec("W", V::RealArray)
           .default_to(1.0)
           .at_least(0.0)
           .sized(ArraySize::by("n_outputs"))
           .broadcasts()
           .described("weight per constrained coordinate, multiplied by the TaskSetting's"),
       PropertySpec("position_tolerance", V::Real)
           .default_to(0.001)
           .at_least(0.0)
           .described("distance (m) of o2 from the pose aimed at (the setpoint in the constrained "
                      "coordinates, o2 itself in the free ones) for e_<task>_converged"),
       PropertySpec("orientation_tolerance", V::Real)
           .default_to(0.01)
           .at_least(0.0)
           .described("rotation angle (rad) of o2 from that pose for e_<task>_converged")}};
  t.space = OutputSpace::Feature;
  t.tolerance = [](const Config& c) {
    // The engine measures convergence at the pose the controller aims for: the setpoint in the
    // constrained coordinates, where the task is in the free ones (error 0 there).
    ConvergenceTolerance tol;
    tol.position = c.real("position_tolerance");
    tol.orientation = c.real("orientation_tolerance");
    return tol;
  };
  t.make_controller = [](const Config& c,
                         const DeployContext& ctx) -> std::unique_ptr<ConstraintController> {
    Diagnostics local;
    Diagnostics& diags = ctx.diags != nullptr ? *ctx.diags : local;
    std::vector<std::uint8_t> flags = selection(c, ctx, diags);
    if (flags.empty()) return nullptr;
    return std::make_unique<PartialFeedForward>(std::move(flags), copy(c.reals("Kp")),
                                                copy(c.reals("Kff")), copy(c.reals("W")));
  };
  return t;
}

}  // namespace itasc::runtime
