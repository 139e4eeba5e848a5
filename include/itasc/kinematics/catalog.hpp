// Which URDF a Robot or Object of a model uses: the shipped robots and objects by component type
// (the paper's `iTaSC::pr2Robot`, `iTaSC::FixedObject`, ...), or any URDF named in the entity's
// config (property `urdf`, a file:// URI).
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "itasc/core/diagnostic.hpp"
#include "itasc/kinematics/model.hpp"

namespace itasc::kinematics {

struct ShippedModel {
  std::string_view type;     // component type in a model, e.g. "iTaSC::pr2Robot"
  std::string_view name;     // short name for `itasc robot NAME`, e.g. "pr2"
  std::string_view file;     // relative to itasc::data_dir(), e.g. "robots/pr2.urdf"
  bool object;               // an Object (joints not controlled) rather than a Robot
  std::string_view summary;  // one line for listings
};

// Every shipped robot and object, robots first.
std::span<const ShippedModel> shipped_models();

// The entry whose type or short name is `type_or_name`, or nullptr.
const ShippedModel* find_shipped(std::string_view type_or_name);

// Absolute path of the shipped URDF for a component type (or short name); nullopt when unknown.
std::optional<std::string> shipped_urdf_for_type(std::string_view type);

// The URDF an entity uses: `urdf_uri` (a file:// URI from its config, relative to the model file's
// folder `model_dir`) when given, else the shipped URDF of its type. nullopt when neither names
// one (a type we do not ship and no urdf property) or the URI is not a file:// URI.
std::optional<std::string> urdf_for_entity(std::string_view type,
                                           std::optional<std::string_view> urdf_uri,
                                           std::string_view model_dir);

// `arg` as `itasc robot` takes it: a path to a URDF file, or a shipped type or short name.
std::optional<std::string> resolve_urdf_argument(std::string_view arg);

// Loads (once per path and process; later calls reuse the model) the URDF at `path`. For
// verification, which asks for the same robot many times.
const Model* cached_model(const std::string& path, Diagnostics& diags, bool controlled = true);

// The frames (links) a model may reference as `entity.link`, for a shipped type or a URDF path;
// nullopt (with diagnostics) when the URDF does not load.
std::optional<std::vector<std::string>> frame_names_for(std::string_view type_or_path,
                                                        Diagnostics& diags);

}  // namespace itasc::kinematics
