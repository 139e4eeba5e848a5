// Model-defined frames (model_frames.cpp): the `frames` property of robots and objects.
#pragma once

#include <string>

#include "itasc/kinematics/model.hpp"
#include "itasc/runtime/properties.hpp"

namespace itasc::runtime {

// Adds the frames `frames` (the checked `frames` property) declares to `model`, reporting each
// bad one (at the line the model wrote it); false when any was bad. `urdf` names the model's file
// in messages.
bool add_model_frames(const ConfigValue& frames, kinematics::Model& model, const std::string& urdf,
                      Diagnostics& diags);

}  // namespace itasc::runtime
