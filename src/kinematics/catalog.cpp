#include "itasc/kinematics/catalog.hpp"

#include <map>
#include <memory>
#include <mutex>

#include "itasc/core/files.hpp"
#include "itasc/core/source.hpp"

namespace itasc::kinematics {

namespace {

constexpr ShippedModel kShipped[] = {
    {"iTaSC::pr2Robot", "pr2", "robots/pr2.urdf", false,
     "Willow Garage PR2: fixed base, torso lift, two 7-DOF arms, head pan/tilt"},
    {"itasc::youBot", "youbot", "robots/youbot.urdf", false,
     "KUKA youBot: planar base (x, y, yaw) and the 5-DOF arm"},
    {"itasc::panda", "panda", "robots/panda.urdf", false, "Franka Emika Panda: 7-DOF arm and hand"},
    {"itasc::Cupboard", "cupboard", "robots/cupboard.urdf", true,
     "cupboard with an upper drawer (prismatic, 0..0.45 m), its handle and its rim"},
    {"iTaSC::FixedObject", "fixed_object", "robots/fixed_object.urdf", true,
     "a fixed object with one frame, handle"},
};

// Other spellings of the same types seen in models (the paper mixes iTaSC and itasc).
struct Alias {
  std::string_view alias;
  std::string_view type;
};
constexpr Alias kAliases[] = {
    {"itasc::pr2Robot", "iTaSC::pr2Robot"},   {"iTaSC::youBot", "itasc::youBot"},
    {"iTaSC::panda", "itasc::panda"},         {"iTaSC::Cupboard", "itasc::Cupboard"},
    {"itasc::FixedObject", "iTaSC::FixedObject"},
};

}  // namespace

std::span<const ShippedModel> shipped_models() { return kShipped; }

const ShippedModel* find_shipped(std::string_view type_or_name) {
  for (const Alias& a : kAliases)
    if (a.alias == type_or_name) type_or_name = a.type;
  for (const ShippedModel& s : kShipped)
    if (s.type == type_or_name || s.name == type_or_name) return &s;
  return nullptr;
}

std::optional<std::string> shipped_urdf_for_type(std::string_view type) {
  const ShippedModel* s = find_shipped(type);
  if (s == nullptr) return std::nullopt;
  std::string dir = data_dir();
  if (!dir.empty() && dir.back() != '/') dir += '/';
  return dir + std::string(s->file);
}

std::optional<std::string> urdf_for_entity(std::string_view type,
                                           std::optional<std::string_view> urdf_uri,
                                           std::string_view model_dir) {
  if (urdf_uri) {
    // A model's reference: confined to its folder as include is (itasc/core/files.hpp).
    FileRef ref = resolve_model_file(*urdf_uri, model_dir, FileScope::for_model(model_dir));
    // A missing file inside is the URDF loader's to report; anything else is no URDF at all.
    if (!ref.ok() && ref.status != FileStatus::NotFound) return std::nullopt;
    return std::move(ref.path);
  }
  return shipped_urdf_for_type(type);
}

std::optional<std::string> resolve_urdf_argument(std::string_view arg) {
  if (auto shipped = shipped_urdf_for_type(arg)) return shipped;
  if (auto uri = resolve_file_uri(arg, "")) return uri;
  if (arg.empty()) return std::nullopt;
  return std::string(arg);
}

const Model* cached_model(const std::string& path, Diagnostics& diags, bool controlled) {
  struct Entry {
    std::optional<Model> model;
    Diagnostics diags;
  };
  static std::mutex mutex;
  static std::map<std::pair<std::string, bool>, std::unique_ptr<Entry>> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto& slot = cache[{path, controlled}];
  if (!slot) {
    slot = std::make_unique<Entry>();
    LoadOptions options;
    options.controlled = controlled;
    slot->model = load_urdf_file(path, slot->diags, options);
  }
  diags.append(slot->diags);
  return slot->model ? &*slot->model : nullptr;
}

std::optional<std::vector<std::string>> frame_names_for(std::string_view type_or_path,
                                                        Diagnostics& diags) {
  const auto path = resolve_urdf_argument(type_or_path);
  if (!path) return std::nullopt;
  const ShippedModel* s = find_shipped(type_or_path);
  const Model* m = cached_model(*path, diags, s == nullptr || !s->object);
  if (m == nullptr) return std::nullopt;
  return m->frame_names();
}

}  // namespace itasc::kinematics
