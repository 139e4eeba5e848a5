// The types of libraries linked into `itasc` beside the runtime: itasc::RosDriver (itasc_ros)
// joins the built-in registry, so a model's Driver can name it and `itasc check` knows it.
#include "itasc/drivers/ros.hpp"
#include "itasc/runtime/registry.hpp"

namespace {
const itasc::runtime::RegisterBuiltin ros_driver_registered(&itasc::drivers::ros_driver_type);
}  // namespace
