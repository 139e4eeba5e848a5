// The compiled Model of the shipped example, the catalog, and load_and_check's passes.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "itasc/core/source.hpp"
#include "itasc/model/model.hpp"
#include "itasc/runtime/registry.hpp"
#include "support.hpp"

namespace itasc::model {
namespace {

// The verifier's catalog, made from the component registry (the one list of types).
const Catalog& builtin_catalog() {
  static const Catalog catalog = runtime::builtin_registry().catalog();
  return catalog;
}
LoadAndCheckOptions with_catalog() {
  LoadAndCheckOptions o;
  o.catalog = &builtin_catalog();
  return o;
}

const std::string kExample = "tests/corpus/paper_listings/app.lua";

// The 1-based line of the first line of `file` containing `needle` (0 when absent), so that
// location assertions follow the file instead of hard-coding its layout.
int line_of(const std::string& file, const std::string& needle) {
  std::istringstream in(read_file(file).value_or(""));
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.find(needle) != std::string::npos) return n;
  }
  return 0;
}

class Example : public ::testing::Test {
 protected:
  void SetUp() override {
    std::filesystem::current_path(ITASC_SOURCE_DIR);
    m = load_and_check(kExample, with_catalog(), diags);
    ASSERT_TRUE(m.has_value());
  }
  Diagnostics diags;
  std::optional<Model> m;
};

TEST_F(Example, LoadsWithoutAnyDiagnostic) {
  EXPECT_TRUE(diags.empty());
  EXPECT_EQ(m->file, kExample);
  EXPECT_EQ(m->base_dir, "tests/corpus/paper_listings");
  EXPECT_EQ(m->source_files,
            (std::vector<std::string>{kExample, "tests/corpus/paper_listings/itasc.lua",
                                      "tests/corpus/paper_listings/tasks.lua"}));
}

TEST_F(Example, ApplicationLevel) {
  EXPECT_EQ(m->application.name, "simple_open_drawer");
  EXPECT_EQ(m->application.uri, "be.kuleuven.mech.rob.app.drawer_simpr2");
  EXPECT_EQ(m->application.dsl_version, "0.1");
  ASSERT_TRUE(m->application.fsm.has_value());
  EXPECT_EQ(m->application.fsm->file, "tests/corpus/paper_listings/app_supervisor.lua");
  EXPECT_EQ(m->application.fsm->origin.path, "app.fsm.fsm");

  ASSERT_EQ(m->setpoint_generators.size(), 2u);
  const SetpointGenerator& g = m->setpoint_generators[0];
  EXPECT_EQ(g.name, "open_drawer_trajectory_generator");
  EXPECT_EQ(g.type, "trajectory_generators::nAxesGeneratorPos");
  EXPECT_EQ(g.package, "naxes_joint_generator");
  ASSERT_EQ(g.config.size(), 1u);
  EXPECT_EQ(g.config[0].kind, ConfigSource::Kind::File);
  EXPECT_EQ(g.config[0].file, "tests/corpus/paper_listings/open_drawer_traj_gen.cpf");
  EXPECT_EQ(m->tasks[g.task.index].name, "pull_drawer_handle");
  EXPECT_EQ(m->tasks[m->setpoint_generators[1].task.index].name, "keep_joint_config");
  EXPECT_EQ(g.task.origin.path, "app.setpoint_generators[1].task");
  EXPECT_EQ(g.task.origin.where.line, line_of(kExample, "task=\"pull_drawer_handle\""));

  ASSERT_EQ(m->drivers.size(), 1u);
  EXPECT_EQ(m->drivers[0].name, "pr2_driver");
  EXPECT_EQ(m->drivers[0].uri, "file://pr2driver.lua");
  EXPECT_EQ(m->drivers[0].file, "tests/corpus/paper_listings/pr2driver.lua");
  EXPECT_TRUE(m->drivers[0].type.empty());
  EXPECT_EQ(m->robots[m->drivers[0].robot.index].name, "pr2");
}

TEST_F(Example, RobotsObjectsAndScene) {
  const std::string itasc_file = "tests/corpus/paper_listings/itasc.lua";
  EXPECT_EQ(m->itasc.name, "simple_open_drawer_task");
  ASSERT_EQ(m->robots.size(), 1u);
  EXPECT_EQ(m->robots[0].name, "pr2");
  EXPECT_EQ(m->robots[0].type, "iTaSC::pr2Robot");
  EXPECT_EQ(m->robots[0].package, "itasc_pr2");
  ASSERT_EQ(m->robots[0].config.size(), 1u);
  EXPECT_EQ(m->robots[0].config[0].file, "tests/corpus/paper_listings/pr2robot.cpf");
  EXPECT_EQ(m->robots[0].config[0].origin.path, "app.itasc.robots[1].config[1]");
  EXPECT_EQ(m->robots[0].origin.where.file, itasc_file);
  EXPECT_EQ(m->robots[0].origin.where.line, line_of(itasc_file, "robots = { Robot{"));
  ASSERT_EQ(m->objects.size(), 1u);
  EXPECT_EQ(m->objects[0].type, "iTaSC::FixedObject");

  ASSERT_EQ(m->scene.size(), 2u);
  EXPECT_EQ(m->scene[0].entity.kind, EntityKind::Robot);
  EXPECT_EQ(m->scene[1].entity.kind, EntityKind::Object);
  EXPECT_EQ(m->scene[1].entity.index, 0u);
  EXPECT_EQ(m->scene[1].position, (std::array<double, 3>{0.75, -0.19, 0.75}));
  EXPECT_EQ(m->scene[1].rotation, (std::array<double, 9>{1, 0, 0, 0, 1, 0, 0, 0, 1}));
  EXPECT_EQ(m->scene[1].entity.origin.path, "app.itasc.scene[2].object");
  EXPECT_EQ(m->scene[1].location_origin.path, "app.itasc.scene[2].location");
}

TEST_F(Example, TaskSettingsResolveToIndices) {
  const std::string itasc_file = "tests/corpus/paper_listings/itasc.lua";
  ASSERT_EQ(m->task_settings.size(), 2u);
  const TaskSetting& pull = m->task_settings[0];
  EXPECT_EQ(m->tasks[pull.task.index].name, "pull_drawer_handle");
  EXPECT_EQ(pull.priority, 1);
  EXPECT_EQ(pull.weight, 1.0);
  ASSERT_TRUE(pull.o1 && pull.o2);
  EXPECT_EQ(pull.o1->entity.kind, EntityKind::Object);
  EXPECT_EQ(m->entity_name(pull.o1->entity.kind, pull.o1->entity.index), "upper_drawer");
  EXPECT_EQ(pull.o1->frame, "handle");
  EXPECT_EQ(pull.o2->entity.kind, EntityKind::Robot);
  EXPECT_EQ(pull.o2->frame, "r_gripper_tool_frame");
  EXPECT_EQ(pull.o1->entity.origin.path, "app.itasc.task_settings[1].o1");
  EXPECT_EQ(pull.o1->entity.origin.where.file, itasc_file);
  EXPECT_EQ(pull.o1->entity.origin.where.line, line_of(itasc_file, "o1 = \"upper_drawer.handle\""));
  EXPECT_FALSE(pull.robot.has_value());

  const TaskSetting& keep = m->task_settings[1];
  EXPECT_EQ(keep.priority, 2);
  ASSERT_TRUE(keep.robot.has_value());
  EXPECT_EQ(keep.robot->index, 0u);
  EXPECT_FALSE(keep.o1.has_value());
  // Each task knows its one setting.
  EXPECT_EQ(m->tasks[0].setting, 0u);
  EXPECT_EQ(m->tasks[1].setting, 1u);
}

TEST_F(Example, TasksVkcAndCc) {
  const std::string tasks_file = "tests/corpus/paper_listings/tasks.lua";
  ASSERT_EQ(m->tasks.size(), 2u);
  const Task& pull = m->tasks[0];
  EXPECT_EQ(pull.uri, "be.kuleuven.mech.rob.task.pull_handle");
  ASSERT_TRUE(pull.vkc.has_value());
  EXPECT_EQ(pull.vkc->type, "iTaSC::VKC_sixDof");
  using P = ChainPrimitive;
  EXPECT_EQ(pull.vkc->chain,
            (std::vector<P>{P::TransZ, P::RotZ, P::TransX, P::RotX, P::RotY, P::RotZ}));
  EXPECT_EQ(pull.vkc->chain_origin.path, "app.itasc.tasks[1].vkc.config[2].chain");
  EXPECT_EQ(pull.vkc->chain_origin.where.line, line_of(tasks_file, "{chain={"));
  ASSERT_EQ(pull.vkc->primitive_origins.size(), 6u);
  EXPECT_EQ(pull.vkc->primitive_origins[2].path, "app.itasc.tasks[1].vkc.config[2].chain[3]");
  EXPECT_EQ(pull.vkc->primitive_origins[2].where.line, line_of(tasks_file, "{chain={"));
  ASSERT_EQ(pull.vkc->config.size(), 2u);
  EXPECT_EQ(pull.vkc->config[0].kind, ConfigSource::Kind::File);
  EXPECT_EQ(pull.vkc->config[1].kind, ConfigSource::Kind::Inline);
  EXPECT_EQ(pull.vkc->config[1].properties.get("chain")->array.size(), 6u);
  EXPECT_EQ(pull.cc.type, "iTaSC::CC_sixDof_pff");
  EXPECT_EQ(pull.cc.config[0].file, "tests/corpus/paper_listings/CC_sixDof_pff.cpf");
  EXPECT_EQ(pull.cc.type_origin.path, "app.itasc.tasks[1].cc.type");
  ASSERT_TRUE(pull.fsm.has_value());
  EXPECT_EQ(pull.fsm->file, "tests/corpus/paper_listings/sixDof_pff_supervisor.lua");

  const Task& keep = m->tasks[1];
  EXPECT_FALSE(keep.vkc.has_value());
  EXPECT_EQ(keep.cc.type, "iTaSC::CC_PDFJoints");
  EXPECT_EQ(keep.origin.path, "app.itasc.tasks[2]");

  EXPECT_EQ(m->solver.type, "iTaSC::WDLSPriorVelSolver");
  EXPECT_EQ(m->solver.name, "Solver");
  EXPECT_EQ(to_string(ChainPrimitive::RotY), "RotY");
}

TEST(LoadAndCheck, RunsTheExtraPassesOnTheCompiledModel) {
  std::filesystem::current_path(ITASC_SOURCE_DIR);
  LoadAndCheckOptions options = with_catalog();
  std::size_t seen_tasks = 0;
  options.passes.push_back({"count", [&](const Model& m, Diagnostics&) { seen_tasks = m.tasks.size(); }});
  options.passes.push_back({"frames", [](const Model& m, Diagnostics& d) {
                              d.error(m.task_settings[0].o1->entity.origin.path,
                                      "frame 'handle' not found", m.task_settings[0].o1->entity.origin.where);
                            }});
  Diagnostics diags;
  EXPECT_FALSE(load_and_check(kExample, options, diags).has_value());
  EXPECT_EQ(seen_tasks, 2u);
  ASSERT_EQ(diags.size(), 1u);
  EXPECT_EQ(format_line(diags.items()[0]),
            "tests/corpus/paper_listings/itasc.lua:" +
                std::to_string(line_of("tests/corpus/paper_listings/itasc.lua", "o1 = \"upper_drawer")) +
                ": err@ app.itasc.task_settings[1].o1: frame 'handle' not found");
}

TEST(LoadAndCheck, ATypeMissingFromTheGivenCatalogIsUnresolved) {
  std::filesystem::current_path(ITASC_SOURCE_DIR);
  Catalog catalog = builtin_catalog();
  std::erase_if(catalog.types, [](const ComponentType& t) { return t.name == "iTaSC::pr2Robot"; });
  LoadAndCheckOptions options;
  options.catalog = &catalog;
  Diagnostics diags;
  EXPECT_FALSE(load_and_check(kExample, options, diags).has_value());
  ASSERT_EQ(diags.size(), 1u);
  EXPECT_EQ(diags.items()[0].message, "failed to resolve Robot.type: iTaSC::pr2Robot");
  EXPECT_EQ(diags.items()[0].path, "app");
}

TEST(LoadAndCheck, WithoutACatalogNothingIsLoaded) {
  Diagnostics diags;
  EXPECT_FALSE(load_and_check(kExample, {}, diags).has_value());
  ASSERT_EQ(diags.size(), 1u);
  EXPECT_EQ(diags.items()[0].message, "no component catalog to check the model's types against");
}

TEST(LoadAndCheck, AnAliasCompilesToTheTypesNameAndItsShippedUrdf) {
  itasc::testing::ModelCopy m("tests/corpus/paper_listings", "alias");
  ASSERT_EQ(m.replace("itasc.lua", "type = \"iTaSC::pr2Robot\"", "type = \"itasc::pr2Robot\""), 1);
  Diagnostics diags;
  const auto model = load_and_check(m.path("app.lua"), with_catalog(), diags);
  ASSERT_TRUE(model.has_value()) << itasc::testing::rendered(diags);
  EXPECT_EQ(model->robots[0].type, "iTaSC::pr2Robot");
  EXPECT_EQ(model->robots[0].shipped_urdf, "robots/pr2.urdf");
  EXPECT_EQ(model->objects[0].shipped_urdf, "robots/fixed_object.urdf");
}

TEST(LoadAndCheck, WarningsAloneStillGiveAModel) {
  // The paper's listings asking for a newer meta-model (tests/corpus/paper_outdated_version).
  itasc::testing::ModelCopy outdated("tests/corpus/paper_listings", "outdated_version");
  ASSERT_EQ(outdated.replace("itasc.lua", "dsl_version = '0.1'", "dsl_version = '0.2'"), 1);
  Diagnostics diags;
  auto m = load_and_check(outdated.path("app.lua"), with_catalog(), diags);
  ASSERT_TRUE(m.has_value()) << itasc::testing::rendered(diags);
  EXPECT_EQ(diags.count(Severity::Warning), 1u);
  EXPECT_EQ(m->itasc.dsl_version, "0.2");
}

TEST(Catalog, ThePapersTypesWithTheirKinds) {
  const Catalog& c = builtin_catalog();
  const std::vector<std::pair<std::string, ComponentKind>> expected = {
      {"iTaSC::CC_sixDof_pff", ComponentKind::ConstraintController},
      {"iTaSC::VKC_sixDof", ComponentKind::Vkc},
      {"iTaSC::WDLSPriorVelSolver", ComponentKind::Solver},
      {"iTaSC::pr2Robot", ComponentKind::Robot},
      {"iTaSC::FixedObject", ComponentKind::Object},
      {"iTaSC::CC_PDFJoints", ComponentKind::ConstraintController},
      {"trajectory_generators::nAxesGeneratorPos", ComponentKind::SetpointGenerator},
      {"trajectory_generators::SimpleGenerator6D", ComponentKind::SetpointGenerator},
      {"itasc::HQPVelSolver", ComponentKind::Solver},
      {"itasc::JointLimitAvoidance", ComponentKind::ConstraintController},
      {"itasc::youBot", ComponentKind::Robot},
      {"itasc::panda", ComponentKind::Robot},
      {"itasc::Cupboard", ComponentKind::Object},
      {"itasc::SimulationDriver", ComponentKind::Driver},
  };
  for (const auto& [name, kind] : expected) {
    const ComponentType* t = c.find(name);
    ASSERT_NE(t, nullptr) << name;
    EXPECT_EQ(t->kind, kind) << name;
    EXPECT_FALSE(t->description.empty()) << name;
  }
  EXPECT_EQ(c.find("iTaSC::nothing"), nullptr);
  // The other spellings resolve to the same entry; suggestions list names only.
  EXPECT_EQ(c.find("itasc::pr2Robot"), c.find("iTaSC::pr2Robot"));
  EXPECT_EQ(c.find("pr2"), c.find("iTaSC::pr2Robot"));
  EXPECT_EQ(c.find("iTaSC::Cupboard"), c.find("itasc::Cupboard"));
  EXPECT_EQ(c.names(ComponentKind::Solver),
            (std::vector<std::string>{"iTaSC::WDLSPriorVelSolver", "itasc::HQPVelSolver"}));
}

TEST(Catalog, AddReplacesAnEntryOfTheSameName) {
  Catalog c;
  c.add({"x::A", ComponentKind::Robot, "first"});
  c.add({"x::A", ComponentKind::Object, "second"});
  ASSERT_EQ(c.types.size(), 1u);
  EXPECT_EQ(c.find("x::A")->kind, ComponentKind::Object);
  EXPECT_EQ(constructor_of(ComponentKind::ConstraintController), "CC");
}

TEST(Check, StructureErrorsAreAllCollected) {
  std::filesystem::current_path(ITASC_SOURCE_DIR);
  Diagnostics diags;
  auto loaded = dsl::load_model("tests/corpus/missing_field_several/app.lua", {}, diags);
  ASSERT_TRUE(loaded.has_value());
  EXPECT_FALSE(check(loaded->root, "tests/corpus/missing_field_several", builtin_catalog(), diags));
  ASSERT_EQ(diags.size(), 2u);
  EXPECT_EQ(diags.items()[0].message, "non-optional field 'type' missing");
  EXPECT_EQ(diags.items()[1].message, "non-optional field 'solver' missing");
}

}  // namespace
}  // namespace itasc::model

namespace itasc::model {
namespace {

// Seeded random damage to the example's three Lua files: whatever the text, loading ends with
// either a model or diagnostics that point at real lines, never a crash or a hang.
TEST(Robustness, RandomlyDamagedModelsEndInDiagnostics) {
  namespace fs = std::filesystem;
  fs::current_path(ITASC_SOURCE_DIR);
  const fs::path dir = fs::temp_directory_path() / ("itasc_fuzz_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::copy("examples/02_open_drawer", dir, fs::copy_options::recursive);
  const std::vector<std::string> files = {"app.lua", "itasc.lua", "tasks.lua"};
  std::vector<std::string> originals;
  for (const std::string& f : files) originals.push_back(*read_file("examples/02_open_drawer/" + f));
  std::mt19937 rng(20131103);
  const std::string alphabet = "{}[]()\",=.;-'x1 \nTaskRobot";
  int with_errors = 0;
  for (int iter = 0; iter < 150; ++iter) {
    const std::size_t which = rng() % files.size();
    std::string text = originals[which];
    const int edits = 1 + static_cast<int>(rng() % 3);
    for (int e = 0; e < edits && !text.empty(); ++e) {
      const std::size_t at = rng() % text.size();
      const std::size_t len = 1 + rng() % 12;
      switch (rng() % 3) {
        case 0: text.erase(at, len); break;
        case 1: text.insert(at, text.substr(rng() % text.size(), len)); break;
        default: text[at] = alphabet[rng() % alphabet.size()]; break;
      }
    }
    for (std::size_t i = 0; i < files.size(); ++i) {
      std::ofstream((dir / files[i]).string(), std::ios::binary) << (i == which ? text : originals[i]);
    }
    Diagnostics diags;
    const auto m = load_and_check((dir / "app.lua").string(), with_catalog(), diags);
    EXPECT_EQ(m.has_value(), !diags.has_errors()) << "iteration " << iter;
    with_errors += diags.has_errors() ? 1 : 0;
    for (const Diagnostic& d : diags.items()) {
      EXPECT_FALSE(d.message.empty()) << "iteration " << iter;
      // Lua puts an error at the end of the file on the line after the last newline.
      if (d.where.known() && d.where.line > 1) {
        EXPECT_TRUE(source_line(d.where.file, d.where.line - 1).has_value())
            << "iteration " << iter << ": " << format_line(d);
      }
    }
  }
  // The damage is real: most variants are broken.
  EXPECT_GT(with_errors, 75);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace itasc::model
