// trajectory_generators::Lissajous: two of a task's outputs trace a Lissajous figure
//   x(tau) = cx + A sin(a tau + delta),   y(tau) = cy + B sin(b tau)
// (a, b in rad/s), the other outputs held where the task was when the generator started. The
// figure closes after one period T = 2 pi q / b where a / b = p / q in lowest terms.
//
// Smooth start and stop: over the first `ramp_time` seconds the figure's clock tau speeds up from
// 0 to real time (d tau / dt follows the quintic 10u^3 - 15u^4 + 6u^5), and the setpoint blends
// from where the task was to the figure's first point; after `periods` periods of figure time
// (0: until stopped) it slows down to rest in the same way. The setpoint's velocity is continuous
// and zero at both ends, so the feed-forward never jumps. Without a ramp the setpoint starts on the
// figure at full speed.
#pragma once

#include <array>
#include <vector>

#include "itasc/runtime/components.hpp"

namespace itasc::runtime {

struct LissajousFigure {
  std::array<int, 2> axes{0, 1};      // the outputs x and y drive (0-based)
  std::array<double, 2> amplitude{};  // A, B
  std::array<double, 2> frequency{};  // a, b (rad/s)
  double phase = 0.0;                 // delta (rad)
  std::array<double, 2> centre{};     // cx, cy
  int periods = 0;                    // figure periods until finished; 0: endless
  double ramp_time = 0.0;             // s, of the smooth start and stop
};

// T of the figure: 2 pi q / b for a / b = p / q with q <= max_denominator; 0 when the ratio is no
// such fraction (the figure never closes).
double lissajous_period(double a, double b, int max_denominator = 100) noexcept;

// The figure's clock: tau(t) and d tau / dt for a figure of `total` figure-seconds (0: endless)
// with ramps of `ramp` seconds at both ends (ruckig-style: a pure function of t).
struct LissajousClock {
  double tau = 0.0, rate = 0.0;
};
LissajousClock lissajous_clock(double t, double ramp, double total) noexcept;

class LissajousGenerator final : public SetpointGenerator {
 public:
  // `outputs`: the task's (at least 2; figure.axes within them); figure.frequency with a period.
  LissajousGenerator(std::size_t outputs, const LissajousFigure& figure);

  std::size_t size() const noexcept override { return pos_.size(); }
  Status start(std::span<const double> current) noexcept override;
  void stop() noexcept override;
  Status set_goal(std::span<const double>) noexcept override { return {}; }  // has none
  Status step(double dt) noexcept override;
  std::span<const double> position() const noexcept override { return pos_; }
  std::span<const double> velocity() const noexcept override { return vel_; }
  bool running() const noexcept override { return running_; }
  bool finished() const noexcept override { return finished_; }

  double period() const noexcept { return period_; }
  // Real time the whole figure takes: periods * T + ramp_time (the two half-speed ramps); 0 when
  // endless.
  double duration() const noexcept;
  double time() const noexcept { return t_; }
  // The figure's point and velocity at figure time tau (no blend, no ramp).
  std::array<double, 2> point(double tau) const noexcept;

 private:
  void sample() noexcept;

  LissajousFigure f_;
  double period_ = 0.0;
  std::vector<double> start_, pos_, vel_;
  std::array<double, 2> offset_{};  // start minus the figure's first point, blended away
  double t_ = 0.0;
  bool running_ = false, finished_ = false;
};

}  // namespace itasc::runtime
