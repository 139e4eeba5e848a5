// Semantic checks of a structurally valid tree (section VI of the paper: references, files,
// incompatible entities, duplicate names, versions), the compile step, and load_and_check.
#include <filesystem>
#include <map>
#include <unordered_map>
#include <unordered_set>

#include "itasc/core/files.hpp"
#include "itasc/core/source.hpp"
#include "itasc/core/suggest.hpp"
#include "itasc/model/model.hpp"

namespace itasc::model {
namespace {

using dsl::Value;
using meta::index;
using meta::join;

const std::vector<Value>& entries(const Value* list) {
  static const std::vector<Value> none;
  return list != nullptr ? list->array : none;
}

std::string str(const Value& v, std::string_view key) { return std::string(v.get_string(key)); }

SourceRegion where_of(const Value& v, std::string_view key) {
  const dsl::Field* f = v.field(key);
  return f ? f->where : v.where;
}

struct Entity {
  std::string cls;  // Robot, Object, Task, ...
  std::string name;
  SourceRegion where;
  std::string path;
};

std::string article(std::string_view word) {
  const bool vowel =
      !word.empty() && std::string_view("AEIOUaeiou").find(word[0]) != std::string_view::npos;
  return std::string(vowel ? "an " : "a ") + std::string(word);
}

std::string at(const SourceRegion& r) {
  return r.known() ? r.file + (r.line > 0 ? ":" + std::to_string(r.line) : "") : "?";
}

class Checker {
 public:
  Checker(const Value& root, std::string base_dir, const Catalog& catalog, Diagnostics& diags)
      : app_(root), itasc_(*root.get("itasc")), base_dir_(std::move(base_dir)),
        catalog_(catalog), d_(diags) {}

  void run() {
    collect_names();
    versions();
    duplicate_names();
    references();
    types();
    files(app_, "app");
    task_settings();
    scene();
    drivers();
  }

 private:
  void collect_names() {
    auto add = [&](const std::vector<Value>& list, const std::string& path, const char* cls,
                   std::vector<Entity>* into) {
      for (std::size_t i = 0; i < list.size(); ++i) {
        Entity e{cls, str(list[i], "name"), where_of(list[i], "name"), index(path, i)};
        all_.push_back(e);
        if (into) into->push_back(e);
      }
    };
    all_.push_back({"Application", str(app_, "name"), where_of(app_, "name"), "app"});
    all_.push_back({"iTASC", str(itasc_, "name"), where_of(itasc_, "name"), "app.itasc"});
    add(entries(itasc_.get("robots")), "app.itasc.robots", "Robot", &robots_);
    add(entries(itasc_.get("objects")), "app.itasc.objects", "Object", &objects_);
    add(entries(itasc_.get("tasks")), "app.itasc.tasks", "Task", &tasks_);
    for (const Entity& e : robots_) robot_set_.insert(e.name);
    for (const Entity& e : objects_) object_set_.insert(e.name);
    for (const Entity& e : tasks_) task_set_.insert(e.name);
    const Value& solver = *itasc_.get("solver");
    all_.push_back({"Solver", str(solver, "name"), where_of(solver, "name"), "app.itasc.solver"});
    add(entries(app_.get("setpoint_generators")), "app.setpoint_generators", "SetpointGenerator",
        nullptr);
    add(entries(app_.get("drivers")), "app.drivers", "Driver", nullptr);
  }

  void version(const Value& level, const std::string& path) {
    const Value* v = level.get("dsl_version");
    if (v == nullptr || v->string == kDslVersion) return;
    d_.warning(join(path, "dsl_version"),
               "Current iTaSC meta-model version number " + std::string(kDslVersion) +
                   ", does not match required version number " + v->string,
               v->where);
  }

  void versions() {
    version(app_, "app");
    version(itasc_, "app.itasc");
    const auto& tasks = entries(itasc_.get("tasks"));
    for (std::size_t i = 0; i < tasks.size(); ++i) version(tasks[i], index("app.itasc.tasks", i));
  }

  void duplicate_names() {
    std::map<std::string, const Entity*> first;
    for (const Entity& e : all_) {
      auto [it, fresh] = first.emplace(e.name, &e);
      if (fresh) continue;
      d_.error("", "duplicate use of name " + e.name, e.where,
               "'" + e.name + "' is also the name of the " + it->second->cls + " at " +
                   at(it->second->where) + " (" + it->second->path + ")");
    }
  }

  static std::vector<std::string> names(const std::vector<Entity>& es) {
    std::vector<std::string> out;
    for (const Entity& e : es) out.push_back(e.name);
    return out;
  }
  // Lookups by name are hashed: a model of thousands of tasks is checked in linear time.
  bool has(const std::vector<Entity>& es, const std::string& name) const {
    if (&es == &robots_) return robot_set_.count(name) != 0;
    if (&es == &objects_) return object_set_.count(name) != 0;
    if (&es == &tasks_) return task_set_.count(name) != 0;
    for (const Entity& e : es) {
      if (e.name == name) return true;
    }
    return false;
  }

  // `err@ app: failed to resolve SceneElement.robot: PR3`, located at the field.
  void unresolved(const std::string& what, const std::string& name, const SourceRegion& where,
                  const std::vector<Entity>& candidates, const char* expected_cls) {
    std::string help = did_you_mean(name, names(candidates));
    if (help.empty()) {
      for (const Entity& e : all_) {
        if (e.name == name) {
          help = "'" + name + "' is " + article(e.cls) + ", not " + article(expected_cls);
          break;
        }
      }
    }
    if (help.empty()) {
      if (candidates.empty()) {
        help = std::string("the model declares no ") + expected_cls;
      } else {
        help = std::string("known ") + expected_cls + " names: ";
        for (std::size_t i = 0; i < candidates.size(); ++i) {
          help += (i ? ", " : "") + candidates[i].name;
        }
      }
    }
    d_.error("app", "failed to resolve " + what + ": " + name, where, help);
  }

  void ref(const Value& v, const char* key, const char* cls, const std::vector<Entity>& in,
           const char* expected_cls) {
    const Value* r = v.get(key);
    if (r == nullptr || has(in, r->string)) return;
    unresolved(std::string(cls) + "." + key, r->string, r->where, in, expected_cls);
  }

  void frame_ref(const Value& setting, const char* key) {
    const Value* r = setting.get(key);
    if (r == nullptr) return;
    const std::string& s = r->string;
    const auto dot = s.find('.');
    const bool well_formed = dot != std::string::npos && dot != 0 && dot + 1 != s.size();
    if (well_formed && (has(robots_, s.substr(0, dot)) || has(objects_, s.substr(0, dot)))) return;
    std::vector<Entity> entities = robots_;
    entities.insert(entities.end(), objects_.begin(), objects_.end());
    if (!well_formed) {
      d_.error("app", std::string("failed to resolve TaskSetting.") + key + ": " + s, r->where,
               std::string("write ") + key + " = \"<robot or object>.<frame>\", e.g. \"" +
                   (entities.empty() ? std::string("pr2") : entities.front().name) +
                   ".<frame>\"");
      return;
    }
    const std::string entity = s.substr(0, dot);
    std::string help;
    if (auto m = closest_match(entity, names(entities))) {
      help = "did you mean '" + *m + s.substr(dot) + "'?";
    }
    if (help.empty()) {
      unresolved(std::string("TaskSetting.") + key, s, r->where, entities, "Robot or Object");
      return;
    }
    d_.error("app", std::string("failed to resolve TaskSetting.") + key + ": " + s, r->where,
             help);
  }

  void references() {
    const std::size_t before = d_.count(Severity::Error);
    for (const Value& e : entries(itasc_.get("scene"))) {
      ref(e, "robot", "SceneElement", robots_, "Robot");
      ref(e, "object", "SceneElement", objects_, "Object");
    }
    scene_resolved_ = d_.count(Severity::Error) == before;
    for (const Value& s : entries(itasc_.get("task_settings"))) {
      const std::size_t n = d_.count(Severity::Error);
      ref(s, "task", "TaskSetting", tasks_, "Task");
      if (d_.count(Severity::Error) != n) settings_resolved_ = false;
      frame_ref(s, "o1");
      frame_ref(s, "o2");
      ref(s, "robot", "TaskSetting", robots_, "Robot");
    }
    for (const Value& g : entries(app_.get("setpoint_generators"))) {
      ref(g, "task", "SetpointGenerator", tasks_, "Task");
    }
    for (const Value& dr : entries(app_.get("drivers"))) {
      ref(dr, "robot", "Driver", robots_, "Robot");
    }
  }

  void type(const Value& entity, const std::string& path, ComponentKind kind) {
    const Value* t = entity.get("type");
    if (t == nullptr) return;
    const std::string cls(constructor_of(kind));
    const ComponentType* found = catalog_.find(t->string);
    if (found == nullptr) {
      std::string help = did_you_mean(t->string, catalog_.names(kind));
      if (help.empty()) help = did_you_mean(t->string, catalog_.all_names());
      if (help.empty()) {
        help = "known " + cls + " types: ";
        const auto known = catalog_.names(kind);
        for (std::size_t i = 0; i < known.size(); ++i) help += (i ? ", " : "") + known[i];
      }
      d_.error("app", "failed to resolve " + cls + ".type: " + t->string, t->where, help);
      return;
    }
    if (found->kind != kind) {
      d_.error(join(path, "type"),
               t->string + " is a " + std::string(constructor_of(found->kind)) + " type, not a " +
                   cls + " type",
               t->where, did_you_mean(t->string, catalog_.names(kind)));
    }
  }

  void types() {
    const auto& robots = entries(itasc_.get("robots"));
    for (std::size_t i = 0; i < robots.size(); ++i) {
      type(robots[i], index("app.itasc.robots", i), ComponentKind::Robot);
    }
    const auto& objects = entries(itasc_.get("objects"));
    for (std::size_t i = 0; i < objects.size(); ++i) {
      type(objects[i], index("app.itasc.objects", i), ComponentKind::Object);
    }
    const auto& tasks = entries(itasc_.get("tasks"));
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      const std::string p = index("app.itasc.tasks", i);
      if (const Value* vkc = tasks[i].get("vkc")) type(*vkc, join(p, "vkc"), ComponentKind::Vkc);
      type(*tasks[i].get("cc"), join(p, "cc"), ComponentKind::ConstraintController);
    }
    type(*itasc_.get("solver"), "app.itasc.solver", ComponentKind::Solver);
    const auto& gens = entries(app_.get("setpoint_generators"));
    for (std::size_t i = 0; i < gens.size(); ++i) {
      type(gens[i], index("app.setpoint_generators", i), ComponentKind::SetpointGenerator);
    }
    const auto& drivers = entries(app_.get("drivers"));
    for (std::size_t i = 0; i < drivers.size(); ++i) {
      type(drivers[i], index("app.drivers", i), ComponentKind::Driver);
    }
  }

  // Every file:// URI anywhere in the model names an existing file next to the model.
  void files(const Value& v, const std::string& path) {
    if (v.is_string() && v.string.rfind("file://", 0) == 0) {
      // Confined as include is (itasc/core/files.hpp): inside the model's folder, symlinks
      // resolved, a regular file of bounded size.
      const FileRef r = resolve_model_file(v.string, base_dir_, FileScope::for_model(base_dir_));
      if (r.status == FileStatus::NotFound) {
        d_.error(path, "non-existing configuration file " + v.string.substr(7), v.where,
                 "looked for " + r.path);
      } else if (!r.ok()) {
        d_.error(path, r.message, v.where, r.help);
      }
      return;
    }
    for (const dsl::Field& f : v.fields) files(f.value, join(path, f.key));
    for (std::size_t i = 0; i < v.array.size(); ++i) files(v.array[i], index(path, i));
  }

  void task_settings() {
    const auto& settings = entries(itasc_.get("task_settings"));
    const auto& tasks = entries(itasc_.get("tasks"));
    std::map<std::string, std::size_t> setting_of;  // task name -> first setting
    std::unordered_map<std::string, std::size_t> task_index;  // task name -> first task
    for (std::size_t i = 0; i < tasks.size(); ++i) task_index.emplace(str(tasks[i], "name"), i);
    for (std::size_t i = 0; i < settings.size(); ++i) {
      const Value& s = settings[i];
      const std::string path = index("app.itasc.task_settings", i);
      const std::string task = str(s, "task");
      auto [it, fresh] = setting_of.emplace(task, i);
      if (!fresh && has(tasks_, task)) {
        d_.error(join(path, "task"), "task '" + task + "' has a second TaskSetting",
                 where_of(s, "task"),
                 "a task has exactly one TaskSetting; the first is at " +
                     at(settings[it->second].where) + " (" +
                     index("app.itasc.task_settings", it->second) + ")");
      }
      const bool o1 = s.get("o1") != nullptr, o2 = s.get("o2") != nullptr;
      const bool robot = s.get("robot") != nullptr;
      if (o1 != o2) {
        d_.error(path, std::string("non-optional field '") + (o1 ? "o2" : "o1") + "' missing",
                 s.where, "o1 and o2 come as a pair: the two frames the task relates");
        continue;
      }
      if (!o1 && !robot) {
        d_.error(path,
                 "TaskSetting needs o1 and o2 (a task between two frames) or robot (a "
                 "joint-space task)",
                 s.where);
        continue;
      }
      if (o1 && str(s, "o1") == str(s, "o2")) {
        d_.error(
            join(path, "o2"), "o1 and o2 are the same frame '" + str(s, "o1") + "'",
            where_of(s, "o2"),
            "o1 and o2 are the two ends of the task's VKC: a frame never moves relative to itself");
      }
      // The task's own shape decides which of the two it needs.
      if (const auto ti = task_index.find(task); ti != task_index.end()) {
        const Value& t = tasks[ti->second];
        if (t.get("vkc") != nullptr && !o1) {
          d_.error(path, "task '" + task + "' has a VKC: its TaskSetting needs o1 and o2",
                   s.where, "the VKC spans the space between frame o1 and frame o2");
        } else if (t.get("vkc") == nullptr && !robot) {
          d_.error(path,
                   "task '" + task +
                       "' has no VKC: its TaskSetting needs robot (the robot whose joints it "
                       "constrains)",
                   s.where);
        }
      }
    }
    // After a misspelled TaskSetting.task the task it meant has none: said already.
    for (std::size_t i = 0; i < tasks.size() && settings_resolved_; ++i) {
      const std::string name = str(tasks[i], "name");
      if (setting_of.count(name) != 0) continue;
      d_.error(index("app.itasc.tasks", i), "task '" + name + "' has no TaskSetting",
               where_of(tasks[i], "name"),
               "add TaskSetting{task = \"" + name +
                   "\", weight = 1.0, priority = 1, ...} to app.itasc.task_settings");
    }
  }

  void scene() {
    const auto& scene = entries(itasc_.get("scene"));
    std::map<std::string, std::size_t> placed;
    for (std::size_t i = 0; i < scene.size(); ++i) {
      const Value& e = scene[i];
      const bool is_robot = e.get("robot") != nullptr;
      const std::string name = str(e, is_robot ? "robot" : "object");
      auto [it, fresh] = placed.emplace((is_robot ? "robot " : "object ") + name, i);
      if (!fresh) {
        d_.error(index("app.itasc.scene", i), "'" + name + "' is placed in the scene twice",
                 e.where, "the first SceneElement is at " + at(scene[it->second].where));
      }
    }
    auto need = [&](const std::vector<Entity>& es, const char* field) {
      for (const Entity& e : es) {
        if (placed.count(std::string(field) + " " + e.name) != 0) continue;
        d_.error(e.path, e.cls + " '" + e.name + "' has no place in the scene", e.where,
                 "add SceneElement{" + std::string(field) + " = \"" + e.name +
                     "\", location = Frame{...}} to app.itasc.scene");
      }
    };
    // After a misspelled SceneElement reference the entity it meant is unplaced: said already.
    if (!scene_resolved_) return;
    need(robots_, "robot");
    need(objects_, "object");
  }

  // One driver per robot: two would both command its joints.
  void drivers() {
    const auto& drivers = entries(app_.get("drivers"));
    std::map<std::string, std::size_t> driver_of;  // robot name -> first driver
    for (std::size_t i = 0; i < drivers.size(); ++i) {
      const Value* robot = drivers[i].get("robot");
      if (robot == nullptr || !has(robots_, robot->string)) continue;  // reported as unresolved
      auto [it, fresh] = driver_of.emplace(robot->string, i);
      if (fresh) continue;
      d_.error(index("app.drivers", i) + ".robot",
               "robot '" + robot->string + "' has a second Driver", robot->where,
               "a robot has exactly one driver; the first is at " + at(drivers[it->second].where) +
                   " (" + index("app.drivers", it->second) + ")");
    }
  }

  const Value& app_;
  const Value& itasc_;
  std::string base_dir_;
  const Catalog& catalog_;
  Diagnostics& d_;
  std::vector<Entity> all_, robots_, objects_, tasks_;
  std::unordered_set<std::string> robot_set_, object_set_, task_set_;
  bool scene_resolved_ = true;
  bool settings_resolved_ = true;
};

// ---- compile ---------------------------------------------------------------------------------

class Compiler {
 public:
  Compiler(const Value& root, std::string base_dir, const Catalog& catalog)
      : app_(root), base_dir_(std::move(base_dir)), catalog_(catalog) {}

  Model run(const std::string& file) {
    Model m;
    m.file = file;
    m.base_dir = base_dir_;
    const Value& itasc = *app_.get("itasc");
    level(app_, "app", m.application);
    level(itasc, "app.itasc", m.itasc);

    const auto& robots = entries(itasc.get("robots"));
    for (std::size_t i = 0; i < robots.size(); ++i) {
      Robot r;
      r.name = str(robots[i], "name");
      component(robots[i], index("app.itasc.robots", i), r);
      m.robots.push_back(std::move(r));
    }
    const auto& objects = entries(itasc.get("objects"));
    for (std::size_t i = 0; i < objects.size(); ++i) {
      Object o;
      o.name = str(objects[i], "name");
      component(objects[i], index("app.itasc.objects", i), o);
      m.objects.push_back(std::move(o));
    }
    const auto& tasks = entries(itasc.get("tasks"));
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      const std::string p = index("app.itasc.tasks", i);
      Task t;
      level(tasks[i], p, t);
      if (const Value* v = tasks[i].get("vkc")) {
        Vkc vkc;
        component(*v, join(p, "vkc"), vkc);
        chain(*v, join(p, "vkc"), vkc);
        t.vkc = std::move(vkc);
      }
      component(*tasks[i].get("cc"), join(p, "cc"), t.cc);
      task_of_.emplace(t.name, m.tasks.size());  // the first of a name, as Model::find_task
      m.tasks.push_back(std::move(t));
    }
    const auto& scene = entries(itasc.get("scene"));
    for (std::size_t i = 0; i < scene.size(); ++i) {
      const std::string p = index("app.itasc.scene", i);
      const Value& e = scene[i];
      ScenePlacement sp;
      sp.origin = {e.where, p};
      const bool is_robot = e.get("robot") != nullptr;
      const char* key = is_robot ? "robot" : "object";
      sp.entity = entity(m, str(e, key), {where_of(e, key), join(p, key)});
      const Value* location = e.get("location");
      sp.location_origin = {location->where, join(p, "location")};
      if (location->cls == "External") {
        using Source = ScenePlacement::External::Source;
        ScenePlacement::External x;
        x.source = location->get("tf") != nullptr ? Source::Tf : Source::Topic;
        x.name = str(*location, x.source == Source::Tf ? "tf" : "topic");
        x.has_initial = location->get("initial") != nullptr;
        sp.external = std::move(x);
        if (!sp.external->has_initial) {
          m.scene.push_back(std::move(sp));  // identity until measured
          continue;
        }
        location = location->get("initial");
      }
      const Value& frame = *location;
      const Value& rot = *frame.get("M");
      static const char* const names[9] = {"X_x", "Y_x", "Z_x", "X_y", "Y_y",
                                           "Z_y", "X_z", "Y_z", "Z_z"};
      for (int k = 0; k < 9; ++k) sp.rotation[static_cast<std::size_t>(k)] = rot.get(names[k])->number;
      const Value& pos = *frame.get("p");
      sp.position = {pos.get("X")->number, pos.get("Y")->number, pos.get("Z")->number};
      m.scene.push_back(std::move(sp));
    }
    const auto& settings = entries(itasc.get("task_settings"));
    for (std::size_t i = 0; i < settings.size(); ++i) {
      const std::string p = index("app.itasc.task_settings", i);
      const Value& s = settings[i];
      TaskSetting ts;
      ts.origin = {s.where, p};
      ts.task = index_ref(task_of_.at(str(s, "task")), s, "task", p);
      if (const Value* w = s.get("weight")) ts.weight = w->number;
      ts.weight_origin = {where_of(s, "weight"), join(p, "weight")};
      ts.priority = static_cast<int>(s.get("priority")->number);
      ts.priority_origin = {where_of(s, "priority"), join(p, "priority")};
      if (const Value* tt = s.get("transition_time")) ts.transition_time = tt->number;
      for (const char* key : {"o1", "o2"}) {
        if (s.get(key) == nullptr) continue;
        const std::string text = str(s, key);
        const auto dot = text.find('.');
        FrameRef f;
        f.entity = entity(m, text.substr(0, dot), {where_of(s, key), join(p, key)});
        f.frame = text.substr(dot + 1);
        (std::string_view(key) == "o1" ? ts.o1 : ts.o2) = std::move(f);
      }
      if (s.get("robot") != nullptr) {
        ts.robot = index_ref(*m.find_robot(str(s, "robot")), s, "robot", p);
      }
      if (m.tasks[ts.task.index].setting == kUnset) m.tasks[ts.task.index].setting = i;
      m.task_settings.push_back(std::move(ts));
    }
    const Value& solver = *itasc.get("solver");
    m.solver.name = str(solver, "name");
    component(solver, "app.itasc.solver", m.solver);

    const auto& gens = entries(app_.get("setpoint_generators"));
    for (std::size_t i = 0; i < gens.size(); ++i) {
      const std::string p = index("app.setpoint_generators", i);
      SetpointGenerator g;
      g.name = str(gens[i], "name");
      component(gens[i], p, g);
      g.task = index_ref(task_of_.at(str(gens[i], "task")), gens[i], "task", p);
      m.setpoint_generators.push_back(std::move(g));
    }
    const auto& drivers = entries(app_.get("drivers"));
    for (std::size_t i = 0; i < drivers.size(); ++i) {
      const std::string p = index("app.drivers", i);
      const Value& dv = drivers[i];
      Driver dr;
      dr.name = str(dv, "name");
      dr.type = str(dv, "type");
      if (const ComponentType* t = catalog_.find(dr.type)) dr.type = t->name;
      dr.uri = str(dv, "file");
      if (!dr.uri.empty()) dr.file = confined(dr.uri);
      dr.robot = index_ref(*m.find_robot(str(dv, "robot")), dv, "robot", p);
      dr.origin = {dv.where, p};
      dr.type_origin = {where_of(dv, dr.uri.empty() ? "type" : "file"),
                        join(p, dr.uri.empty() ? "type" : "file")};
      m.drivers.push_back(std::move(dr));
    }
    return m;
  }

  static constexpr std::size_t kUnset = static_cast<std::size_t>(-1);

 private:
  // A file reference the checker accepted (so confined to the model's folder); "" otherwise.
  std::string confined(const std::string& uri) const {
    FileRef r = resolve_model_file(uri, base_dir_, FileScope::for_model(base_dir_));
    return r.ok() ? std::move(r.path) : std::string();
  }

  void level(const Value& v, const std::string& path, Level& l) {
    l.name = str(v, "name");
    l.uri = str(v, "uri");
    l.dsl_version = str(v, "dsl_version");
    l.origin = {v.where, path};
    if (const Value* f = v.get("fsm")) {
      FsmRef fr;
      fr.uri = f->get_string("fsm");
      fr.file = confined(fr.uri);
      fr.origin = {where_of(*f, "fsm"), join(join(path, "fsm"), "fsm")};
      l.fsm = std::move(fr);
    }
  }
  void level(const Value& v, const std::string& path, Task& t) {
    level(v, path, static_cast<Level&>(t));
    t.setting = kUnset;
  }

  void component(const Value& v, const std::string& path, Component& c) {
    c.type = str(v, "type");
    // An alias compiles to the type's name: later layers look types up by name only.
    if (const ComponentType* t = catalog_.find(c.type)) {
      c.type = t->name;
      c.shipped_urdf = t->urdf;
    }
    c.package = str(v, "package");
    c.origin = {v.where, path};
    c.type_origin = {where_of(v, "type"), join(path, "type")};
    const auto& config = entries(v.get("config"));
    for (std::size_t i = 0; i < config.size(); ++i) {
      ConfigSource src;
      src.origin = {config[i].where, index(join(path, "config"), i)};
      if (config[i].is_string()) {
        src.kind = ConfigSource::Kind::File;
        src.uri = config[i].string;
        src.file = confined(src.uri);
      } else {
        src.kind = ConfigSource::Kind::Inline;
        src.properties = config[i];
      }
      c.config.push_back(std::move(src));
    }
  }

  void chain(const Value& v, const std::string& path, Vkc& vkc) {
    const auto& config = entries(v.get("config"));
    for (std::size_t i = 0; i < config.size(); ++i) {
      const Value* ch = config[i].is_table() ? config[i].get("chain") : nullptr;
      if (ch == nullptr) continue;
      vkc.chain_origin = {ch->where, join(index(join(path, "config"), i), "chain")};
      for (std::size_t j = 0; j < ch->array.size(); ++j) {
        const Value& p = ch->array[j];
        static const char* const prims[] = {"TransX", "TransY", "TransZ", "RotX", "RotY", "RotZ"};
        for (int k = 0; k < 6; ++k) {
          if (p.string == prims[k]) vkc.chain.push_back(static_cast<ChainPrimitive>(k));
        }
        vkc.primitive_origins.push_back({p.where, index(vkc.chain_origin.path, j)});
      }
      return;
    }
  }

  EntityRef entity(const Model& m, const std::string& name, Origin o) {
    EntityRef r;
    r.name = name;
    r.origin = std::move(o);
    if (auto i = m.find_robot(name)) {
      r.kind = EntityKind::Robot;
      r.index = *i;
    } else {
      r.kind = EntityKind::Object;
      r.index = *m.find_object(name);
    }
    return r;
  }

  IndexRef index_ref(std::size_t i, const Value& v, const char* key, const std::string& path) {
    return IndexRef{i, str(v, key), {where_of(v, key), join(path, key)}};
  }

  const Value& app_;
  std::string base_dir_;
  const Catalog& catalog_;
  std::unordered_map<std::string, std::size_t> task_of_;  // hashed: thousands of tasks are fine
};

}  // namespace

std::string_view to_string(ChainPrimitive p) {
  switch (p) {
    case ChainPrimitive::TransX: return "TransX";
    case ChainPrimitive::TransY: return "TransY";
    case ChainPrimitive::TransZ: return "TransZ";
    case ChainPrimitive::RotX: return "RotX";
    case ChainPrimitive::RotY: return "RotY";
    case ChainPrimitive::RotZ: return "RotZ";
  }
  return "?";
}

namespace {
template <class V>
std::optional<std::size_t> find_named(const V& v, std::string_view name) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (v[i].name == name) return i;
  }
  return std::nullopt;
}
}  // namespace

std::optional<std::size_t> Model::find_robot(std::string_view name) const {
  return find_named(robots, name);
}
std::optional<std::size_t> Model::find_object(std::string_view name) const {
  return find_named(objects, name);
}
std::optional<std::size_t> Model::find_task(std::string_view name) const {
  return find_named(tasks, name);
}
const std::string& Model::entity_name(EntityKind kind, std::size_t index) const {
  return kind == EntityKind::Robot ? robots.at(index).name : objects.at(index).name;
}

bool check(const dsl::Value& root, const std::string& base_dir, const Catalog& catalog,
           Diagnostics& diags) {
  const std::size_t before = diags.count(Severity::Error);
  if (!meta::check(application_spec(), root, "app", diags)) return false;
  Checker(root, base_dir, catalog, diags).run();
  return diags.count(Severity::Error) == before;
}

std::optional<Model> compile(const dsl::Value& root, const std::string& model_file,
                             const Catalog& catalog, Diagnostics& diags) {
  const std::string base_dir = parent_dir(model_file);
  if (!check(root, base_dir, catalog, diags)) return std::nullopt;
  return Compiler(root, base_dir, catalog).run(model_file);
}

std::optional<Model> load_and_check(const std::string& path, const LoadOptions& options,
                                    Diagnostics& diags) {
  if (options.catalog == nullptr) {
    diags.error("", "no component catalog to check the model's types against",
                {}, "load models with itasc::load() (include/itasc/load.hpp), which gives the "
                    "component registry's");
    return std::nullopt;
  }
  const Catalog& catalog = *options.catalog;
  auto loaded = dsl::load_model(path, options.dsl, diags);
  if (!loaded) return std::nullopt;
  auto model = compile(loaded->root, path, catalog, diags);
  if (!model) return std::nullopt;
  model->source_files = loaded->files;
  const std::size_t before = diags.count(Severity::Error);
  for (const VerificationPass& pass : options.passes) pass.run(*model, diags);
  if (diags.count(Severity::Error) != before) return std::nullopt;
  return model;
}

}  // namespace itasc::model
