// One registry: every name of a shipped robot or object type (its name and its aliases, from
// runtime::builtin_registry()) is accepted by `itasc robot` and by `itasc check` in a model, and a
// name the registry does not have is refused by both. A type a library registers from its own
// static initialiser joins the registry whichever initialiser runs first.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <string>

#include "itasc/core/source.hpp"
#include "itasc/runtime/registry.hpp"
#include "support.hpp"

namespace {

int status_of(const std::string& args) {
  const int st =
      std::system((itasc::testing::itasc_binary() + " " + args + " >/dev/null 2>&1").c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

TEST(OneRegistry, ItascRobotTakesEveryNameOfEveryShippedType) {
  int names = 0;
  for (const itasc::runtime::ComponentType& t : itasc::runtime::builtin_registry().types()) {
    if (t.urdf.empty()) continue;
    EXPECT_EQ(status_of("robot " + t.name), 0) << t.name;
    for (const std::string& alias : t.aliases) EXPECT_EQ(status_of("robot " + alias), 0) << alias;
    names += 1 + static_cast<int>(t.aliases.size());
  }
  EXPECT_EQ(names, 18);  // six types, each with its other spelling and its short name
}

TEST(OneRegistry, ItascCheckTakesTheSameNamesInAModel) {
  const itasc::runtime::Registry& r = itasc::runtime::builtin_registry();
  for (const char* robot : {"iTaSC::pr2Robot", "itasc::pr2Robot", "pr2"}) {
    for (const char* object : {"itasc::Cupboard", "iTaSC::Cupboard", "cupboard"}) {
      ASSERT_EQ(r.find(robot), r.find("iTaSC::pr2Robot"));
      ASSERT_EQ(r.find(object), r.find("itasc::Cupboard"));
      itasc::testing::ModelCopy m("examples/02_open_drawer", "registry_names");
      m.replace("itasc.lua", "type = \"iTaSC::pr2Robot\"", std::string("type = \"") + robot + "\"");
      m.replace("itasc.lua", "type = \"itasc::Cupboard\"",
                std::string("type = \"") + object + "\"");
      EXPECT_EQ(status_of("check " + m.path("app.lua")), 0) << robot << ", " << object;
    }
  }
}

TEST(OneRegistry, ANameTheRegistryLacksIsRefusedByBoth) {
  ASSERT_EQ(itasc::runtime::builtin_registry().find("pr3"), nullptr);
  EXPECT_EQ(status_of("robot pr3"), 2);
  itasc::testing::ModelCopy m("examples/02_open_drawer", "registry_unknown");
  ASSERT_EQ(m.replace("itasc.lua", "type = \"iTaSC::pr2Robot\"", "type = \"pr3\""), 1);
  EXPECT_EQ(status_of("check " + m.path("app.lua")), 1);
}

// A library's RegisterBuiltin that runs after something has already asked for the registry (the
// `itasc robot` usage text does, from a static initialiser, in the itasc binary) still joins it.
itasc::runtime::ComponentType late_driver_type() {
  itasc::runtime::ComponentType t{"test::LateDriver", itasc::model::ComponentKind::Driver,
                                  "registered after the registry was first made",
                                  itasc::runtime::driver_properties()};
  return t;
}

TEST(OneRegistry, ARegistrationAfterTheFirstLookupJoinsTheRegistry) {
  const itasc::runtime::Registry& r = itasc::runtime::builtin_registry();
  ASSERT_EQ(r.find("test::LateDriver"), nullptr);
  const itasc::runtime::RegisterBuiltin late(&late_driver_type);
  const itasc::runtime::ComponentType* t = r.find("test::LateDriver");
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->kind, itasc::model::ComponentKind::Driver);
  EXPECT_NE(r.catalog().find("test::LateDriver"), nullptr);  // what `itasc check` resolves with
}

// The itasc binary's drivers above the runtime (MuJoCo, ROS) register from their own libraries'
// static initialisers; `itasc check` knows them, and still knows the shipped robots.
TEST(OneRegistry, ItascCheckKnowsTheDriversRegisteredByTheirLibraries) {
  for (const char* driver : {"itasc::MujocoDriver", "itasc::RosDriver"}) {
    itasc::testing::ModelCopy m("examples/02_open_drawer", "registry_driver");
    ASSERT_EQ(m.replace("pr2driver.lua", "type = \"itasc::SimulationDriver\"",
                        std::string("type = \"") + driver + "\""),
              1);
    const std::string out = m.path("check.txt");
    const int st = std::system(
        (itasc::testing::itasc_binary() + " check " + m.path("app.lua") + " >" + out + " 2>&1")
            .c_str());
    const std::string text = itasc::read_file(out).value_or("");
    EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << driver << "\n" << text;
    EXPECT_EQ(text, m.path("app.lua") + ": 0 errors, 0 warnings\n") << driver;
  }
}

}  // namespace
