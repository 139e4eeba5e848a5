#include "itasc/kinematics/verify.hpp"

#include <tinyxml2.h>

#include <algorithm>

#include "itasc/core/files.hpp"
#include "itasc/core/source.hpp"
#include "itasc/core/suggest.hpp"
#include "itasc/kinematics/urdf_files.hpp"
#include "itasc/kinematics/vkc.hpp"
#include "itasc/model/model.hpp"

namespace itasc::kinematics {

namespace {

// The `urdf` property of a .cpf file (Orocos XML: <simple name="urdf"><value>...</value>).
std::optional<std::string> cpf_property(const std::string& file, const char* name) {
  const std::optional<std::string> text = read_file(file);  // a regular file, size capped
  if (!text) return std::nullopt;
  tinyxml2::XMLDocument doc;
  if (doc.Parse(text->data(), text->size()) != tinyxml2::XML_SUCCESS) return std::nullopt;
  const auto* props = doc.RootElement();
  if (props == nullptr) return std::nullopt;
  for (auto* s = props->FirstChildElement("simple"); s; s = s->NextSiblingElement("simple")) {
    const char* n = s->Attribute("name");
    if (n == nullptr || std::string_view(n) != name) continue;
    const auto* v = s->FirstChildElement("value");
    if (v && v->GetText()) return std::string(v->GetText());
  }
  return std::nullopt;
}

const model::Component& component(const model::Model& m, model::EntityKind kind, std::size_t i) {
  if (kind == model::EntityKind::Robot) return m.robots[i];
  return m.objects[i];
}

}  // namespace

std::optional<EntityUrdf> entity_urdf(const model::Model& m, model::EntityKind kind,
                                      std::size_t index, Diagnostics& diags) {
  const model::Component& c = component(m, kind, index);
  const bool robot = kind == model::EntityKind::Robot;
  const std::string& name = m.entity_name(kind, index);
  const char* what = robot ? "robot" : "object";
  for (const model::ConfigSource& src : c.config) {
    std::optional<std::string> uri;
    if (src.kind == model::ConfigSource::Kind::Inline) {
      if (const dsl::Value* v = src.properties.get("urdf")) {
        if (!v->is_string()) {
          diags.error(src.origin.path + ".urdf",
                      std::string("not a string but a ") + std::string(v->type_name()), v->where);
          return std::nullopt;
        }
        uri = v->string;
      }
    } else {
      uri = cpf_property(src.file, "urdf");
    }
    if (!uri) continue;
    if (uri->rfind("file://", 0) != 0) {
      diags.error(src.origin.path, "urdf of " + std::string(what) + " '" + name +
                                       "' is not a file:// URI: " + *uri,
                  src.origin.where, "write urdf = \"file://my_robot.urdf\", relative to the model file");
      return std::nullopt;
    }
    // Confined as include is: inside the model's folder, symlinks resolved, a regular file.
    FileRef ref = resolve_model_file(*uri, m.base_dir, FileScope::for_model(m.base_dir));
    if (ref.status == FileStatus::NotFound) {
      diags.error(c.origin.path, "non-existing URDF file " + ref.path, c.origin.where);
      return std::nullopt;
    }
    if (!ref.ok()) {
      diags.error(src.origin.path + ".urdf",
                  "urdf of " + std::string(what) + " '" + name + "': " + ref.message,
                  src.origin.where, ref.help);
      return std::nullopt;
    }
    return EntityUrdf{std::move(ref.path), robot};
  }
  if (auto path = urdf_for_entity(c.shipped_urdf, std::nullopt, m.base_dir)) {
    return EntityUrdf{*path, robot};
  }
  diags.error(c.origin.path,
              "no kinematic model for " + std::string(what) + " '" + name + "' of type '" + c.type + "'",
              c.origin.where,
              "give its URDF in its config: config = {{urdf = \"file://my_robot.urdf\"}}");
  return std::nullopt;
}

// (tracing, added) The frames an entity's config adds to its URDF (the `frames` property of robots and
// objects, src/runtime/model_frames.cpp): their names, from inline tables and .cpf files. The
// deployment checks what each says (its link, its offset); here they only count as frames.
static std::vector<std::string> model_defined_frames(const model::Component& c) {
  std::vector<std::string> names;
  for (const model::ConfigSource& s : c.config) {
    if (s.kind == model::ConfigSource::Kind::Inline) {
      const dsl::Value* f = s.properties.get("frames");
      if (f == nullptr || !f->is_table()) continue;
      for (const dsl::Field& x : f->fields) names.push_back(x.key);
      continue;
    }
    const std::optional<std::string> text = read_file(s.file);
    tinyxml2::XMLDocument doc;
    if (!text || doc.Parse(text->data(), text->size()) != tinyxml2::XML_SUCCESS) continue;
    const tinyxml2::XMLElement* root = doc.RootElement();
    for (auto* e = root ? root->FirstChildElement() : nullptr; e; e = e->NextSiblingElement()) {
      const char* n = e->Attribute("name");
      if (n == nullptr || std::string_view(n) != "frames") continue;
      for (auto* f = e->FirstChildElement(); f; f = f->NextSiblingElement()) {
        if (const char* fn = f->Attribute("name")) names.emplace_back(fn);
      }
    }
  }
  return names;
}

void verify_model(const model::Model& m, Diagnostics& diags) {
  // The kinematic model of every entity, loaded once.
  std::vector<const Model*> robots(m.robots.size(), nullptr), objects(m.objects.size(), nullptr);
  auto load = [&](model::EntityKind kind, std::size_t i) -> const Model* {
    const auto urdf = entity_urdf(m, kind, i, diags);
    if (!urdf) return nullptr;
    const model::Component& c = component(m, kind, i);
    if (!read_file(urdf->path)) {
      diags.error(c.origin.path, "non-existing URDF file " + urdf->path, c.origin.where);
      return nullptr;
    }
    Diagnostics urdf_diags;
    const Model* km = cached_model(urdf->path, urdf_diags, urdf->controlled);
    diags.append(urdf_diags);
    if (km == nullptr) {
      diags.error(c.origin.path,
                  "the URDF of " + std::string(kind == model::EntityKind::Robot ? "robot" : "object") +
                      " '" + m.entity_name(kind, i) + "' has errors: " + urdf->path,
                  c.origin.where);
    }
    return km;
  };
  for (std::size_t i = 0; i < m.robots.size(); ++i) robots[i] = load(model::EntityKind::Robot, i);
  for (std::size_t i = 0; i < m.objects.size(); ++i) objects[i] = load(model::EntityKind::Object, i);

  // o1 / o2 name a frame of the entity's URDF.
  for (const model::TaskSetting& ts : m.task_settings) {
    for (const auto* ref : {&ts.o1, &ts.o2}) {
      if (!ref->has_value()) continue;
      const model::FrameRef& f = **ref;
      const Model* km = f.entity.kind == model::EntityKind::Robot ? robots[f.entity.index]
                                                                  : objects[f.entity.index];
      if (km == nullptr || km->frame_index(f.frame)) continue;
      std::vector<std::string> frames = model_defined_frames(component(m, f.entity.kind, f.entity.index));
      if (std::find(frames.begin(), frames.end(), f.frame) != frames.end()) continue;
      const std::string key = ref == &ts.o1 ? "o1" : "o2";
      for (std::string& n : km->frame_names()) frames.push_back(std::move(n));
      std::string help;
      if (auto close = closest_match(f.frame, frames)) {
        help = "did you mean '" + f.entity.name + "." + *close + "'?";
      } else {
        help = "frames of " + f.entity.name + ":";
        for (std::size_t k = 0; k < frames.size() && k < 12; ++k) help += " " + frames[k];
        if (frames.size() > 12) help += " ... (`itasc robot " + km->source() + "` lists them all)";
      }
      diags.error("app", "failed to resolve TaskSetting." + key + ": " + f.entity.name + "." + f.frame,
                  f.entity.origin.where, help);
    }
  }

  // VKC chains span the 6-D relative motion of o2 with respect to o1.
  for (const model::Task& t : m.tasks) {
    if (!t.vkc || t.vkc->chain.empty()) continue;
    std::vector<std::string> names;
    for (model::ChainPrimitive p : t.vkc->chain) names.emplace_back(model::to_string(p));
    for (const ChainProblem& p : check_vkc_chain(names)) {
      diags.error(t.vkc->chain_origin.path, p.message, t.vkc->chain_origin.where, p.help);
    }
  }
}

}  // namespace itasc::kinematics
