// Component types that go wrong on purpose (fault_types.cpp), for the fault tests.
#pragma once

#include "itasc/runtime/registry.hpp"

namespace itasc::testing {

runtime::ComponentType faulty_driver_type();      // test::FaultyDriver
runtime::ComponentType faulty_generator_type();   // test::FaultyGenerator
runtime::ComponentType faulty_controller_type();  // test::FaultyController
runtime::ComponentType failing_solver_type();     // test::FailingSolver
// The built-in registry and the four above.
runtime::Registry fault_registry();

}  // namespace itasc::testing
