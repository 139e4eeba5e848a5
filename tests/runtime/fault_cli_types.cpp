// The fault-injecting test types as built-in types of `itasc_faulty`, a test build of the
// command line: `itasc_faulty run app.lua` runs a model that names them exactly as `itasc run`
// runs any other.
#include "fault_types.hpp"

namespace {
const itasc::runtime::RegisterBuiltin driver{&itasc::testing::faulty_driver_type};
const itasc::runtime::RegisterBuiltin generator{&itasc::testing::faulty_generator_type};
const itasc::runtime::RegisterBuiltin controller{&itasc::testing::faulty_controller_type};
const itasc::runtime::RegisterBuiltin solver{&itasc::testing::failing_solver_type};
}  // namespace
