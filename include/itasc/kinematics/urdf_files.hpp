// Which URDF a Robot or Object of a model uses, and each URDF loaded once per process. The URDF a
// component type ships is the registry's to say (runtime::ComponentType::urdf, compiled into
// model::Component::shipped_urdf); a model overrides it with a `urdf` property (a file:// URI).
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "itasc/core/diagnostic.hpp"
#include "itasc/kinematics/model.hpp"

namespace itasc::kinematics {

// The URDF an entity uses: `urdf_uri` (a file:// URI from its config, relative to the model
// file's folder `model_dir`) when given, else `shipped_urdf` (relative to itasc::data_dir()).
// nullopt when neither names one or the URI is not a file:// URI.
std::optional<std::string> urdf_for_entity(std::string_view shipped_urdf,
                                           std::optional<std::string_view> urdf_uri,
                                           std::string_view model_dir);

// Loads (once per path and process; later calls reuse the model) the URDF at `path`. For
// verification, which asks for the same robot many times.
const KinematicModel* cached_model(const std::string& path, Diagnostics& diags, bool controlled = true);

}  // namespace itasc::kinematics
