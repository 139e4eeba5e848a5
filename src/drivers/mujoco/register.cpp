// itasc::MujocoDriver as a built-in type of the programs that link itasc_mujoco whole.
#include "itasc/drivers/mujoco.hpp"

namespace itasc::drivers {

runtime::ComponentType mujoco_driver_type() {
  runtime::ComponentType t{"itasc::MujocoDriver", model::ComponentKind::Driver,
                           "MuJoCo physics of the scene: URDF inertias and limits, velocity "
                           "servos on the robot joints, gravity, a weld for each grasp",
                           runtime::driver_properties(mujoco_driver_properties())};
  t.make_driver = &make_mujoco_driver;
  t.check_driver = &check_mujoco_driver;
  return t;
}

namespace {
const runtime::RegisterBuiltin kRegistered(&mujoco_driver_type);
}  // namespace

}  // namespace itasc::drivers
