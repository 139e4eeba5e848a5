// The registry entries of the tracing application's component types (issue 14), each made in
// the source file of its component; src/runtime/registry.cpp adds them.
#pragma once

#include <vector>

#include "itasc/runtime/registry.hpp"

namespace itasc::runtime {

ComponentType partial_pff_type();           // itasc::CC_partial_pff (partial_pff.cpp)
ComponentType lissajous_type();             // trajectory_generators::Lissajous (lissajous.cpp)
ComponentType cartesian_generator_type();   // trajectory_generators::CartesianGeneratorPos
// The `frames` property of robots and objects (model_frames.cpp).
PropertySpec frames_property();

}  // namespace itasc::runtime
