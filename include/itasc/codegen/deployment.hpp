// What a generator needs to know beyond the Model itself, read with the runtime's readers (not
// re-implemented here): each component's properties after its .cpf files and inline tables are
// merged and checked against its type (runtime::read_cpf, inline_properties, check_config with
// the registry's specs), and each robot's and object's URDF (kinematics::entity_urdf).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "itasc/core/diagnostic.hpp"
#include "itasc/model/model.hpp"
#include "itasc/runtime/properties.hpp"

namespace itasc::codegen {

// One component as it is deployed: its type and its checked, merged configuration.
struct ComponentFacts {
  std::string name;  // the entity's name; for a task's VKC and CC, the task's name
  std::string type;
  std::string path;                          // model path, e.g. "app.itasc.tasks[1].cc"
  std::vector<runtime::PropertySpec> specs;  // of its type, in the registry's order
  runtime::Config config;                    // a value for every given or defaulted property
};

struct EntityFacts {
  ComponentFacts component;
  bool robot = true;
  std::string urdf;       // resolved path
  std::string root_link;  // the link its SceneElement places (config root_link, else URDF root)
  std::vector<std::string> joints;  // moving joints, in q order
  std::vector<std::string> frames;  // every link
};

struct TaskFacts {
  std::optional<ComponentFacts> vkc;  // feature-space tasks
  ComponentFacts cc;
  int outputs = 0;                 // feature coordinates of the VKC, or joints of the robot
  std::vector<std::string> chain;  // VKC primitives from o1 to o2 (model or config)
};

struct Deployment {
  std::vector<EntityFacts> robots;         // Model::robots order
  std::vector<EntityFacts> objects;        // Model::objects order
  std::vector<TaskFacts> tasks;            // Model::tasks order
  std::vector<ComponentFacts> generators;  // Model::setpoint_generators order
  std::vector<ComponentFacts> drivers;     // Model::drivers order (the driver file's properties)
  ComponentFacts solver;
};

// Reads the facts of a verified model. Diagnostics as `itasc run` would give them; nullopt
// when there is an error.
std::optional<Deployment> read_deployment(const model::Model& m, Diagnostics& diags);

// The sources of a component's config, in order, as the engine reads them.
std::vector<runtime::PropertySource> config_sources(const model::Component& c,
                                                    const std::string& path, Diagnostics& diags);

}  // namespace itasc::codegen
