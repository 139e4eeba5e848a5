// trajectory_generators::Lissajous: the generator and its registry entry.
#include "itasc/runtime/lissajous.hpp"

#include <cmath>

#include "tracing_types.hpp"

namespace itasc::runtime {

namespace {

// The ramp's speed profile on u in [0, 1] (rising 0 -> 1 with zero slope at both ends), its
// slope and its integral from 0 (1/2 at u = 1).
double smooth(double u) noexcept { return u * u * u * (10.0 + u * (-15.0 + 6.0 * u)); }
double smooth_slope(double u) noexcept { return 30.0 * u * u * (1.0 + u * (-2.0 + u)); }
double smooth_integral(double u) noexcept {
  return u * u * u * u * (2.5 + u * (-3.0 + u));
}

}  // namespace

double lissajous_period(double a, double b, int max_denominator) noexcept {
  if (!(a > 0.0) || !(b > 0.0) || !std::isfinite(a) || !std::isfinite(b)) return 0.0;
  const double r = a / b;
  for (int q = 1; q <= max_denominator; ++q) {
    const double p = std::round(r * q);
    if (p >= 1.0 && std::abs(p / q - r) <= 1e-9 * r) return 2.0 * M_PI * q / b;
  }
  return 0.0;
}

LissajousClock lissajous_clock(double t, double ramp, double total) noexcept {
  if (t <= 0.0) return {0.0, ramp > 0.0 ? 0.0 : 1.0};
  if (ramp <= 0.0) {
    if (total > 0.0 && t >= total) return {total, 0.0};
    return {t, 1.0};
  }
  const double end = total > 0.0 ? total + ramp : INFINITY;  // real time of the whole figure
  if (t >= end) return {total, 0.0};
  if (t < ramp) {
    const double u = t / ramp;
    return {ramp * smooth_integral(u), smooth(u)};
  }
  if (t > end - ramp) {
    const double u = (end - t) / ramp;
    return {total - ramp * smooth_integral(u), smooth(u)};
  }
  return {0.5 * ramp + (t - ramp), 1.0};
}

LissajousGenerator::LissajousGenerator(std::size_t outputs, const LissajousFigure& figure)
    : f_(figure),
      period_(lissajous_period(figure.frequency[0], figure.frequency[1])),
      start_(outputs, 0.0),
      pos_(outputs, 0.0),
      vel_(outputs, 0.0) {}

double LissajousGenerator::duration() const noexcept {
  return f_.periods > 0 ? f_.periods * period_ + f_.ramp_time : 0.0;
}

std::array<double, 2> LissajousGenerator::point(double tau) const noexcept {
  return {f_.centre[0] + f_.amplitude[0] * std::sin(f_.frequency[0] * tau + f_.phase),
          f_.centre[1] + f_.amplitude[1] * std::sin(f_.frequency[1] * tau)};
}

Status LissajousGenerator::start(std::span<const double> current) noexcept {
  if (current.size() != pos_.size()) {
    return fail(StatusCode::WrongSize, "Lissajous: the task's outputs differ in size");
  }
  for (double c : current) {
    if (!std::isfinite(c)) return fail(StatusCode::NotFinite, "Lissajous: start not finite");
  }
  std::copy(current.begin(), current.end(), start_.begin());
  const std::array<double, 2> first = point(0.0);
  for (int k = 0; k < 2; ++k) {
    offset_[k] = f_.ramp_time > 0.0 ? current[static_cast<std::size_t>(f_.axes[k])] - first[k] : 0.0;
  }
  t_ = 0.0;
  running_ = true;
  finished_ = false;
  sample();
  return {};
}

void LissajousGenerator::stop() noexcept {
  running_ = false;
  std::fill(vel_.begin(), vel_.end(), 0.0);
}

Status LissajousGenerator::step(double dt) noexcept {
  if (!running_) return {};
  if (!(dt >= 0.0) || !std::isfinite(dt)) {
    return fail(StatusCode::InvalidArgument, "Lissajous: time step not finite or negative");
  }
  t_ += dt;
  sample();
  return {};
}

void LissajousGenerator::sample() noexcept {
  const double total = f_.periods > 0 ? f_.periods * period_ : 0.0;
  const LissajousClock c = lissajous_clock(t_, f_.ramp_time, total);
  std::copy(start_.begin(), start_.end(), pos_.begin());
  std::fill(vel_.begin(), vel_.end(), 0.0);
  const std::array<double, 2> p = point(c.tau);
  const double rate[2] = {
      f_.amplitude[0] * f_.frequency[0] * std::cos(f_.frequency[0] * c.tau + f_.phase),
      f_.amplitude[1] * f_.frequency[1] * std::cos(f_.frequency[1] * c.tau)};
  // The start's offset from the figure fades out over the first ramp.
  double keep = 0.0, keep_rate = 0.0;
  if (f_.ramp_time > 0.0 && t_ < f_.ramp_time) {
    const double u = t_ / f_.ramp_time;
    keep = 1.0 - smooth(u);
    keep_rate = -smooth_slope(u) / f_.ramp_time;
  }
  for (int k = 0; k < 2; ++k) {
    const auto i = static_cast<std::size_t>(f_.axes[k]);
    pos_[i] = p[k] + keep * offset_[k];
    vel_[i] = rate[k] * c.rate + keep_rate * offset_[k];
  }
  finished_ = total > 0.0 && t_ >= total + f_.ramp_time;
  if (finished_) std::fill(vel_.begin(), vel_.end(), 0.0);
}

// ---------------------------------------------------------------------------------------------

namespace {
using V = ValueType;
}

ComponentType lissajous_type() {
  ComponentType t{
      "trajectory_generators::Lissajous",
      model::ComponentKind::SetpointGenerator,
      "two outputs trace x = cx + A sin(a t + phase), y = cy + B sin(b t), the others held; smooth "
      "start and stop",
      {PropertySpec("amplitude", V::RealArray)
           .needed()
           .at_least(0.0)
           .sized(ArraySize::of(2))
           .described("A and B (the outputs' unit: m for a Trans* coordinate)"),
       PropertySpec("frequency", V::RealArray)
           .needed()
           .at_least(1e-6)
           .sized(ArraySize::of(2))
           .described("a and b (rad/s); a / b must be a fraction p / q (q <= 100) so the figure "
                      "closes, after T = 2 pi q / b"),
       PropertySpec("phase", V::Real).default_to(0.0).described("delta (rad)"),
       PropertySpec("centre", V::RealArray)
           .default_to(0.0)
           .sized(ArraySize::of(2))
           .described("cx and cy, in the task's outputs"),
       PropertySpec("axes", V::IntegerArray)
           .no_default()
           .at_least(1)
           .sized(ArraySize::of(2))
           .described("the outputs x and y drive, 1-based (default: 1 and 2)"),
       PropertySpec("periods", V::Count)
           .default_to(0.0)
           .at_most(1e6)
           .described("periods of the figure until e_<generator>_finished; 0: until stopped"),
       PropertySpec("ramp_time", V::Real)
           .default_to(0.0)
           .at_least(0.0)
           .described("s of smooth start (from where the task is onto the figure, from rest) and "
                      "smooth stop; at most one period")}};
  t.make_generator = [](const Config& c,
                        const DeployContext& ctx) -> std::unique_ptr<SetpointGenerator> {
    Diagnostics local;
    Diagnostics& diags = ctx.diags != nullptr ? *ctx.diags : local;
    LissajousFigure f;
    const auto two = [](std::span<const double> v, std::array<double, 2>& out) {
      if (v.size() == 2) out = {v[0], v[1]};
    };
    two(c.reals("amplitude"), f.amplitude);
    two(c.reals("frequency"), f.frequency);
    two(c.reals("centre"), f.centre);
    f.phase = c.real("phase");
    f.periods = static_cast<int>(c.integer("periods"));
    f.ramp_time = c.real("ramp_time");
    bool ok = true;
    if (ctx.outputs < 2) {
      diags.error(ctx.path + ".task",
                  "trajectory_generators::Lissajous needs a task with at least 2 outputs; '" +
                      ctx.name + "' feeds one with " + std::to_string(ctx.outputs),
                  ctx.where);
      return nullptr;
    }
    if (const ConfigValue* a = c.find("axes")) {
      for (int k = 0; k < 2; ++k) {
        const double i = a->reals[static_cast<std::size_t>(k)];
        if (i > ctx.outputs) {
          diags.error(a->model_path,
                      "axis " + std::to_string(static_cast<long long>(i)) + " is beyond the task's " +
                          std::to_string(ctx.outputs) + " outputs",
                      a->where);
          ok = false;
        }
        f.axes[static_cast<std::size_t>(k)] = static_cast<int>(i) - 1;
      }
      if (ok && f.axes[0] == f.axes[1]) {
        diags.error(a->model_path, "x and y drive the same output " + std::to_string(f.axes[0] + 1),
                    a->where);
        ok = false;
      }
    }
    const double period = lissajous_period(f.frequency[0], f.frequency[1]);
    if (const ConfigValue* fr = c.find("frequency"); fr != nullptr && period == 0.0) {
      diags.error(fr->model_path,
                  "frequencies " + std::to_string(f.frequency[0]) + " and " +
                      std::to_string(f.frequency[1]) +
                      " rad/s have no common period (their ratio is no fraction p/q with q <= "
                      "100): the figure never closes",
                  fr->where, "e.g. frequency = {0.6, 0.4}: a 3:2 figure, closed after 2 pi / 0.2 s");
      ok = false;
    }
    if (const ConfigValue* r = c.find("ramp_time"); r != nullptr && period > 0.0 &&
                                                   f.ramp_time > period) {
      diags.error(r->model_path,
                  "ramp_time " + std::to_string(f.ramp_time) + " s is longer than the figure's "
                  "period of " + std::to_string(period) + " s",
                  r->where, "a ramp of a fraction of the period starts and ends the figure smoothly");
      ok = false;
    }
    if (!ok) return nullptr;
    return std::make_unique<LissajousGenerator>(static_cast<std::size_t>(ctx.outputs), f);
  };
  return t;
}

}  // namespace itasc::runtime
