// The iTaSC metamodel (M2) and the compiled model: `check` verifies a loaded value tree against
// the metamodel and the cross-references of the paper; `compile` turns a checked tree into an
// immutable `Model` with every name resolved to an index, for the runtime and the generators.
//
//   Diagnostics diags;
//   std::optional<Model> m = model::load_and_check("examples/02_open_drawer/app.lua", options, diags);
//
// (itasc::load, include/itasc/load.hpp, calls this with the registry's catalog and every later
// pass: what a program wants.)
//
// Every entity and every reference keeps where it was written (`where`) and its model path
// (`path`, e.g. "app.itasc.task_settings[1].o1") so later layers report file:line and path.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "itasc/core/diagnostic.hpp"
#include "itasc/dsl/loader.hpp"
#include "itasc/dsl/value.hpp"
#include "itasc/meta/spec.hpp"
#include "itasc/model/catalog.hpp"

namespace itasc::model {

// The metamodel version this implementation speaks.
inline constexpr std::string_view kDslVersion = "0.1";

// Where something is written: file:line and model path.
struct Origin {
  SourceRegion where;
  std::string path;
};

// A reference by name, resolved to an index into one of Model's vectors.
struct IndexRef {
  std::size_t index = 0;
  std::string name;  // as written
  Origin origin;
};

enum class EntityKind : std::uint8_t { Robot, Object };

// A robot or an object, by index into Model::robots or Model::objects.
struct EntityRef {
  EntityKind kind = EntityKind::Robot;
  std::size_t index = 0;
  std::string name;
  Origin origin;
};

// `o1 = "upper_drawer.handle"`: frame `handle` of object `upper_drawer`.
struct FrameRef {
  EntityRef entity;  // origin: the o1/o2 field
  std::string frame;
};

// One entry of a `config = {...}` list: a property file, or properties written inline.
struct ConfigSource {
  enum class Kind : std::uint8_t { File, Inline };
  Kind kind = Kind::File;
  std::string uri;         // File: as written, "file://pr2robot.cpf"
  std::string file;        // File: resolved path, relative to the model file's folder
  dsl::Value properties;   // Inline: the table as written (plain data, located)
  Origin origin;
};

struct FsmRef {
  std::string uri;   // "file://app_supervisor.lua"
  std::string file;  // resolved path
  Origin origin;     // the `fsm = "file://..."` inside FSM{...}: path "app.fsm.fsm"
};

// The three levels share these (paper section III).
struct Level {
  std::string name;
  std::string uri;
  std::string dsl_version;  // empty when not given
  std::optional<FsmRef> fsm;
  Origin origin;
};

struct Application : Level {};
struct Itasc : Level {};

struct Component {
  std::string type;     // catalog key: the type's name, also where the model wrote an alias
  std::string shipped_urdf;  // the type's URDF from the catalog, relative to data_dir(); or ""
  std::string package;  // empty when not given
  std::vector<ConfigSource> config;
  Origin origin;
  Origin type_origin;
};

struct Robot : Component {
  std::string name;
};
struct Object : Component {
  std::string name;
};

struct ScenePlacement {
  EntityRef entity;
  // Location of the entity in the world: rotation row-major (KDL's Rotation(X_x, Y_x, Z_x,
  // X_y, ...): columns are the entity's axes in world coordinates) and position.
  std::array<double, 9> rotation{1, 0, 0, 0, 1, 0, 0, 0, 1};
  std::array<double, 3> position{0, 0, 0};
  Origin origin;           // the SceneElement
  Origin location_origin;  // the Frame, or the External
  // `location = External{tf = ...}` or `External{topic = ...}`: measured at run time by the
  // driver; rotation and position above are its `initial` Frame (identity when none is given).
  struct External {
    enum class Source : std::uint8_t { Tf, Topic };
    Source source = Source::Tf;
    std::string name;          // the TF frame or the topic
    bool has_initial = false;  // `initial = Frame{...}` given
  };
  std::optional<External> external;
};

enum class ChainPrimitive : std::uint8_t { TransX, TransY, TransZ, RotX, RotY, RotZ };
std::string_view to_string(ChainPrimitive p);

struct Vkc : Component {
  std::vector<ChainPrimitive> chain;  // from o1 to o2; empty when the config gives none
  Origin chain_origin;                // the `chain = {...}` table
  std::vector<Origin> primitive_origins;  // one per chain entry ("...chain[3]")
};

struct ConstraintController : Component {};

struct Task : Level {
  std::optional<Vkc> vkc;  // absent for joint-space tasks
  ConstraintController cc;
  std::size_t setting = 0;  // index into Model::task_settings (each task has exactly one)
};

struct TaskSetting {
  IndexRef task;
  double weight = 1.0;
  int priority = 1;  // lower number = more important
  // Seconds over which a run-time change of this task (enable, disable, weight, priority)
  // blends into the command; 0: at once (the acceleration limits still bound the step).
  double transition_time = 0.0;
  std::optional<FrameRef> o1, o2;
  std::optional<IndexRef> robot;  // into Model::robots: a joint-space task
  Origin origin;
  Origin weight_origin, priority_origin;
};

// Its config holds the solver's parameters (bound_max, damping, ...), as for any component.
struct Solver : Component {
  std::string name;
};

struct SetpointGenerator : Component {
  std::string name;
  IndexRef task;  // the task it feeds
};

struct Driver {
  std::string name;
  std::string type;      // catalog key, empty when `file` is given
  std::string uri;       // `file = "file://pr2driver.lua"`, empty when `type` is given
  std::string file;      // resolved path of uri
  IndexRef robot;        // into Model::robots
  Origin origin;
  Origin type_origin;
};

// An immutable, fully resolved application. Plain data: walk it to run or generate code.
struct Model {
  std::string file;      // the model file given to the loader
  std::string base_dir;  // its folder: file:// URIs resolve against it
  std::vector<std::string> source_files;  // the model file and everything it included

  Application application;
  std::vector<SetpointGenerator> setpoint_generators;
  std::vector<Driver> drivers;

  Itasc itasc;
  std::vector<Robot> robots;
  std::vector<Object> objects;
  std::vector<ScenePlacement> scene;
  std::vector<TaskSetting> task_settings;
  Solver solver;
  std::vector<Task> tasks;

  std::optional<std::size_t> find_robot(std::string_view name) const;
  std::optional<std::size_t> find_object(std::string_view name) const;
  std::optional<std::size_t> find_task(std::string_view name) const;
  const std::string& entity_name(EntityKind kind, std::size_t index) const;
};

// The metamodel as meta specs (one place: src/model/metamodel.cpp). The root is Application.
const meta::Spec& application_spec();

// Structure (the metamodel) and semantics (references, files, chains, names, versions) of a
// loaded tree. `base_dir` is where file:// URIs resolve. True when no error was found.
bool check(const dsl::Value& root, const std::string& base_dir, const Catalog& catalog,
           Diagnostics& diags);

// The Model of a tree that `check` accepted; nullopt (with a diagnostic) otherwise.
std::optional<Model> compile(const dsl::Value& root, const std::string& model_file,
                             const Catalog& catalog, Diagnostics& diags);

// A verification of a later layer on the compiled model (URDF frames, statechart files, ...).
struct VerificationPass {
  std::string name;
  std::function<void(const Model&, Diagnostics&)> run;
};

struct LoadOptions {
  dsl::LoadOptions dsl;
  const Catalog* catalog = nullptr;  // the types a model may name; required (an error without)
  std::vector<VerificationPass> passes;  // run in order after a successful compile
};

// Load, check, compile, then the extra passes. Returns the model when there was no error.
std::optional<Model> load_and_check(const std::string& path, const LoadOptions& options,
                                    Diagnostics& diags);

}  // namespace itasc::model
