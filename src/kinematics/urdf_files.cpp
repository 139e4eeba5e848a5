#include "itasc/kinematics/urdf_files.hpp"

#include <map>
#include <memory>
#include <mutex>

#include "itasc/core/files.hpp"
#include "itasc/core/source.hpp"

namespace itasc::kinematics {

std::optional<std::string> urdf_for_entity(std::string_view shipped_urdf,
                                           std::optional<std::string_view> urdf_uri,
                                           std::string_view model_dir) {
  if (urdf_uri) {
    // A model's reference: confined to its folder as include is (itasc/core/files.hpp).
    FileRef ref = resolve_model_file(*urdf_uri, model_dir, FileScope::for_model(model_dir));
    // A missing file inside is the URDF loader's to report; anything else is no URDF at all.
    if (!ref.ok() && ref.status != FileStatus::NotFound) return std::nullopt;
    return std::move(ref.path);
  }
  if (shipped_urdf.empty()) return std::nullopt;
  return data_dir() + "/" + std::string(shipped_urdf);
}

const KinematicModel* cached_model(const std::string& path, Diagnostics& diags, bool controlled) {
  struct Entry {
    std::optional<KinematicModel> model;
    Diagnostics diags;
  };
  static std::mutex mutex;
  static std::map<std::pair<std::string, bool>, std::unique_ptr<Entry>> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto& slot = cache[{path, controlled}];
  if (!slot) {
    slot = std::make_unique<Entry>();
    UrdfOptions options;
    options.controlled = controlled;
    slot->model = load_urdf_file(path, slot->diags, options);
  }
  diags.append(slot->diags);
  return slot->model ? &*slot->model : nullptr;
}

}  // namespace itasc::kinematics
