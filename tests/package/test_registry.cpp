// One registry: every name of a shipped robot or object type (its name and its aliases, from
// runtime::builtin_registry()) is accepted by `itasc robot` and by `itasc check` in a model, and a
// name the registry does not have is refused by both.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <string>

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
  EXPECT_EQ(names, 15);  // five types, each with its other spelling and its short name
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

}  // namespace
