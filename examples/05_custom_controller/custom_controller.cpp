// A ConstraintController type of your own: my::CappedSpring, a joint-space spring whose speed is
// capped, ydot_d = clamp(Kp (y_d - y), -max_speed, max_speed). It is added to a copy of the
// built-in registry with its properties; load() and deploy() given that registry check the
// model against it by exactly the passes `itasc check` runs on the built-in types.
//
//   custom_controller [app.lua]   moves the Panda home; exit 0 when the cap held and it arrived
#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>

#include <itasc/itasc.hpp>

using namespace itasc;

class CappedSpring final : public runtime::ConstraintController {
 public:
  CappedSpring(std::size_t outputs, double kp, double max_speed)
      : outputs_(outputs), kp_(kp), max_speed_(max_speed) {}
  std::size_t outputs() const noexcept override { return outputs_; }
  // In the control loop: noexcept, no allocation.
  runtime::Status compute(const runtime::CcInput& in,
                          const runtime::CcOutput& out) noexcept override {
    for (std::size_t i = 0; i < outputs_; ++i) {
      out.error[i] = in.y_d[i] - in.y[i];
      out.ydot_d[i] = std::clamp(kp_ * out.error[i], -max_speed_, max_speed_);
      out.weights[i] = 1.0;
    }
    return {};
  }

 private:
  std::size_t outputs_;
  double kp_, max_speed_;
};

// The registry entry: name, kind, properties (checked before anything is built), factory.
runtime::ComponentType capped_spring_type() {
  using runtime::PropertySpec;
  using V = runtime::ValueType;
  runtime::ComponentType t{
      "my::CappedSpring",
      model::ComponentKind::ConstraintController,
      "joint-space spring with a speed cap (y = q)",
      {PropertySpec("Kp", V::Real).default_to(2.0).at_least(0.0).described("stiffness (1/s)"),
       PropertySpec("max_speed", V::Real)
           .needed()
           .at_least(1e-6)
           .described("the speed no joint exceeds (rad/s)")}};
  t.space = runtime::OutputSpace::Joint;
  t.make_controller =
      [](const runtime::Config& c,
         const runtime::DeployContext& ctx) -> std::unique_ptr<runtime::ConstraintController> {
    return std::make_unique<CappedSpring>(static_cast<std::size_t>(ctx.outputs), c.real("Kp"),
                                          c.real("max_speed"));
  };
  return t;
}

int main(int argc, char** argv) {
  const std::string file = argc > 1 ? argv[1] : "app.lua";
  // The built-in types alone do not know my::CappedSpring: the model is refused, as by
  // `itasc check`.
  Diagnostics refused;
  if (load(file, {}, refused)) {
    std::cerr << file << ": loaded without my::CappedSpring registered\n";
    return 1;
  }
  std::cout << "built-in registry: " << format_line(refused.items().front()) << '\n';

  runtime::Registry registry = runtime::builtin_registry();
  registry.add(capped_spring_type());
  CheckOptions check;
  check.registry = &registry;
  runtime::DeployOptions deploy;
  deploy.registry = &registry;

  Diagnostics diags;
  const std::optional<model::Model> app = load(file, check, diags);
  std::unique_ptr<runtime::Engine> engine =
      app ? runtime::Engine::deploy(*app, deploy, diags) : nullptr;
  std::unique_ptr<runtime::Driver> robot = engine ? runtime::make_driver(*engine, diags) : nullptr;
  runtime::Measured measured = engine ? engine->make_measured() : runtime::Measured{};
  runtime::Command command = engine ? engine->make_command() : runtime::Command{};
  if (!robot || !robot->open(measured, diags)) {
    render_text(std::cerr, diags);
    return 1;
  }
  engine->connect(robot.get());

  // No statechart in this model: the program starts the setpoint generator itself.
  runtime::Status s = engine->start(measured);
  if (const runtime::Outcome o = engine->start_generator("home"); !o.ok()) {
    std::cerr << o.message << '\n';
    return 1;
  }
  double fastest = 0.0;
  double error = INFINITY;
  int cycles = 0;
  while (s.ok() && cycles < 10000 && error > 1e-4 && robot->read(measured).ok()) {
    s = engine->update(measured, command);
    // After a fault too: update() made the command zero, the robot must get it.
    if (!robot->write(command, engine->driver_view()).ok() || s.failed()) break;
    for (double v : command.qdot) fastest = std::max(fastest, std::abs(v));
    error = engine->task(0).position_error;
    ++cycles;
  }
  robot->close();
  std::cout << "my::CappedSpring: largest joint error " << error << " rad after " << cycles
            << " cycles (t = " << engine->time() << " s), fastest joint " << fastest
            << " rad/s (max_speed 0.5)\n";
  // The setpoint is far enough that the spring alone would ask for more than the cap.
  const bool capped = fastest <= 0.5 + 1e-9 && fastest > 0.49;
  return s.failed() || error > 1e-4 || !capped ? 1 : 0;
}
