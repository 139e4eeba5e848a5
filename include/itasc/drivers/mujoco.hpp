// itasc::MujocoDriver: the scene in physics (MuJoCo 2.2). One MuJoCo model is built from the
// scene the engine hands over: every robot and object from its URDF (inertias, joint limits,
// efforts, the <dynamics> damping and friction of its joints, collision geometry), placed by its
// SceneElement, under gravity. Each robot joint gets a velocity servo (gain and force limit per
// joint); the command is the servo's setpoint, and what the driver reports back is MuJoCo's
// measured joint positions and velocities, never the command. Grasping is a weld between the
// tool frame and the object frame of a grasp pair, closed by e_grasp only when they are within
// `grasp_distance`; the drawer then moves because the arm pulls it against its friction.
//
//   Diagnostics diags;
//   MujocoDriver driver(MujocoOptions::from(config), context);
//   Measured m = ...;                         // sized as Engine::make_measured()
//   if (!driver.open(m, diags)) { /* diags name the entity and its URDF */ }
//   driver.read(m); driver.write(command, view);  // each control period: `substeps` steps
//
// MuJoCo 2.2 has no API to assemble a model from parts, and its own URDF import merges links
// joined by fixed joints (losing tool frames and handles) and knows no placements; so the driver
// writes one MJCF document from the URDFs (read with urdfdom) and lets MuJoCo compile it.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "itasc/core/diagnostic.hpp"
#include "itasc/runtime/io.hpp"
#include "itasc/runtime/properties.hpp"
#include "itasc/runtime/registry.hpp"

struct mjModel_;
struct mjData_;

namespace itasc::drivers {

// The properties of itasc::MujocoDriver beside every driver's (type, robot, period): the
// SimulationDriver's (so that changing `type` is enough) and the physics ones.
std::vector<runtime::PropertySpec> mujoco_driver_properties();
// Its registry entry (kind Driver, factory and check); the library registers it as a built-in
// type (runtime::RegisterBuiltin) in the programs that link it whole.
runtime::ComponentType mujoco_driver_type();

// One named override ("r_wrist_roll_joint" = 2.0), as written in a RealMap property.
struct JointValue {
  std::string joint;
  double value = 0.0;
};

// What the driver is asked to do, decoded from its checked Config. Plain values: tests build it
// directly.
struct MujocoOptions {
  std::string robot;               // the Driver's robot (initial_positions apply to it)
  double period = 0.0;             // s, the `period` property (0: not given)
  double grasp_distance = 0.01;    // m
  int substeps = 2;                // MuJoCo steps per control period
  double servo_bandwidth = 100.0;  // 1/s: kv = bandwidth * joint inertia at q0
  bool gravity = true;
  bool gravity_compensation = true;           // robot joints carry their links' weight
  bool implicit = false;                      // MuJoCo's implicit integrator, else Euler
  bool contacts = false;                      // contact between collision geometries
  double weld_time_constant = 0.01;           // s, MuJoCo solref of the grasp weld
  std::vector<JointValue> initial_positions;  // robot `robot`'s joints, by URDF name
  std::vector<JointValue> velocity_gains;     // N m s/rad or N s/m, by URDF joint name
  std::vector<JointValue> force_limits;       // N m or N, by URDF joint name (else the effort)
  // Where each of the three was written, for diagnostics (unknown when built by hand).
  SourceRegion initial_positions_at, velocity_gains_at, force_limits_at;

  static MujocoOptions from(const runtime::Config& config);
};

// The factory the registry holds (runtime::DriverFactory).
std::unique_ptr<runtime::Driver> make_mujoco_driver(const runtime::Config& config,
                                                    const runtime::DriverContext& context);
// The checks of the properties against the scene that open() makes too (joint names with a
// did-you-mean, initial positions within the limits), for `itasc check`.
void check_mujoco_driver(const runtime::Config& config, const runtime::DriverContext& context,
                         Diagnostics& diags);
bool check_mujoco_options(const MujocoOptions& options, const runtime::DriverContext& context,
                          Diagnostics& diags);

// Per robot joint: command (servo setpoint) versus measured velocity over the run.
struct VelocityTracking {
  double rms = 0.0;  // rad/s or m/s
  double max = 0.0;
};

class MujocoDriver final : public runtime::Driver {
 public:
  MujocoDriver(MujocoOptions options, const runtime::DriverContext& context);
  ~MujocoDriver() override;
  MujocoDriver(const MujocoDriver&) = delete;
  MujocoDriver& operator=(const MujocoDriver&) = delete;

  // Builds and compiles the model, puts every joint at its initial position, at rest.
  bool open(runtime::Measured& first, Diagnostics& diags) override;
  runtime::Status read(runtime::Measured& measured) noexcept override;
  // Sets the servos' setpoints and steps the physics by one control period.
  runtime::Status write(const runtime::Command& command,
                        const runtime::DriverView& view) noexcept override;
  // e_grasp: closes the weld of the nearest grasp pair within grasp_distance (e_grasped), else
  // e_grasp_failed; e_release: opens every weld (e_released).
  void on_event(std::string_view event, const runtime::DriverView& view,
                const runtime::EventSink& raise) override;
  void close() noexcept override;
  double period() const noexcept override;
  // Setpoints beyond a joint's URDF velocity limit, clamped, since open().
  std::size_t limit_clamps() const noexcept override;

  // Introspection for tools, summaries and tests (valid after open()).
  bool grasping() const noexcept;
  // Distance (m) between the tool frame and the object frame of grasp pair i, in MuJoCo's state.
  double grasp_pair_distance(int pair) const noexcept;
  double simulated_time() const noexcept;
  std::span<const VelocityTracking> tracking() const noexcept;  // Engine::joint_names() order
  // Servo gain and force limit per robot joint, as applied (joint_names() order).
  std::span<const double> velocity_gains() const noexcept;
  std::span<const double> force_limits() const noexcept;
  // The MJCF document the driver compiled.
  const std::string& mjcf() const noexcept;
  const mjModel_* mujoco_model() const noexcept;
  const mjData_* mujoco_data() const noexcept;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace itasc::drivers
