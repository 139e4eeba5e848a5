// The model loader: constructors, the value tree, and where each node is written.
#include <gtest/gtest.h>

#include <filesystem>

#include "itasc/dsl/loader.hpp"

namespace itasc::dsl {
namespace {

const std::string kDir = "tests/dsl/loader/";

class Loader : public ::testing::Test {
 protected:
  void SetUp() override { std::filesystem::current_path(ITASC_SOURCE_DIR); }
  std::optional<LoadResult> load(const std::string& name) {
    return load_model(kDir + name, {}, diags);
  }
  Diagnostics diags;
};

TEST_F(Loader, ConstructorsRecordClassAndCallSite) {
  auto r = load("located.lua");
  ASSERT_TRUE(r.has_value()) << (diags.empty() ? "" : format_line(diags.items()[0]));
  EXPECT_TRUE(diags.empty());
  const Value& app = r->root;
  EXPECT_EQ(app.cls, "Application");
  EXPECT_EQ(app.where.file, kDir + "located.lua");
  EXPECT_EQ(app.where.line, 4);
  EXPECT_EQ(app.where.column, 8);
  // iTaSC is an alias of iTASC.
  EXPECT_EQ(app.get("alias")->cls, "iTASC");
  EXPECT_EQ(app.get("alias")->where.line, 14);
  // A table built elsewhere keeps its own call site.
  EXPECT_EQ(app.get("shared")->cls, "Vector");
  EXPECT_EQ(app.get("shared")->where.line, 3);
  const Value* inc = app.get("from_include");
  EXPECT_EQ(inc->cls, "Task");
  EXPECT_EQ(inc->where.file, kDir + "sub/part.lua");
  EXPECT_EQ(inc->where.line, 1);
  EXPECT_EQ(inc->field("name")->where.line, 2);
  EXPECT_EQ(r->files, (std::vector<std::string>{kDir + "located.lua", kDir + "sub/part.lua"}));
}

TEST_F(Loader, FieldsAreLocatedAtTheirKeysAndKeptInSourceOrder) {
  auto r = load("located.lua");
  ASSERT_TRUE(r.has_value());
  const Value& app = r->root;
  std::vector<std::string> keys;
  for (const Field& f : app.fields) keys.push_back(f.key);
  EXPECT_EQ(keys, (std::vector<std::string>{"name", "note", "list", "alias", "shared",
                                            "from_include", "fn", "after_fn", "[42]"}));
  EXPECT_EQ(app.field("name")->where.line, 5);
  EXPECT_EQ(app.field("name")->where.column, 3);
  EXPECT_EQ(app.field("name")->value.where.column, 10);  // the value itself
  // Comments and long strings do not confuse the reading of the source.
  EXPECT_EQ(app.field("list")->where.line, 8);
  EXPECT_EQ(app.field("after_fn")->where.line, 17);
  EXPECT_EQ(app.get("fn")->kind, ValueKind::Function);
  EXPECT_EQ(app.get_string("[42]"), "numeric key");
}

TEST_F(Loader, PlainTablesAndArrayEntriesAreLocatedInside) {
  auto r = load("located.lua");
  ASSERT_TRUE(r.has_value());
  const Value& list = *r->root.get("list");
  ASSERT_EQ(list.array.size(), 4u);
  EXPECT_EQ(list.array[0].string, "first");
  EXPECT_EQ(list.array[0].where.line, 9);
  const Value& inner = list.array[1];
  EXPECT_EQ(inner.where.line, 10);
  EXPECT_EQ(inner.field("inner")->where.line, 10);
  EXPECT_FALSE(inner.get("inner")->integer);
  EXPECT_EQ(inner.get("inner")->number, 4.0);
  EXPECT_EQ(inner.field("deep")->where.line, 11);
  EXPECT_EQ(inner.get("deep")->array[1].kind, ValueKind::Boolean);
  // Two constructors of one class on one line are told apart.
  EXPECT_EQ(list.array[2].where.column, 5);
  EXPECT_EQ(list.array[3].where.column, 34);
  EXPECT_EQ(list.array[3].get("X")->number, 9);
  EXPECT_TRUE(list.array[3].get("X")->integer);
}

TEST_F(Loader, ConstructorsInALoopShareTheirLine) {
  auto r = load("loop.lua");
  ASSERT_TRUE(r.has_value());
  const Value& tasks = *r->root.get("tasks");
  ASSERT_EQ(tasks.array.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(tasks.array[i].cls, "Task");
    EXPECT_EQ(tasks.array[i].where.line, 2);
    EXPECT_EQ(tasks.array[i].get_string("name"), "t" + std::to_string(i + 1));
  }
}

TEST_F(Loader, AModelMustReturnATable) {
  EXPECT_FALSE(load("returns_number.lua").has_value());
  ASSERT_EQ(diags.size(), 1u);
  EXPECT_EQ(diags.items()[0].message, "the model file returns a number, not an Application");
}

TEST_F(Loader, AnUnreadableFileIsOneDiagnostic) {
  EXPECT_FALSE(load("no_such_file.lua").has_value());
  ASSERT_EQ(diags.size(), 1u);
  EXPECT_EQ(diags.items()[0].message, "cannot read model file tests/dsl/loader/no_such_file.lua");
}

TEST(Value, NumbersPrintAsLuaPrintsThem) {
  EXPECT_EQ(format_number(3, true), "3");
  EXPECT_EQ(format_number(-1, false), "-1.0");
  EXPECT_EQ(format_number(2.5, false), "2.5");
  EXPECT_EQ(format_number(1e20, false), "1e+20");
  EXPECT_EQ(constructor_names().size(), 19u);  // with External (a SceneElement location)
}

}  // namespace
}  // namespace itasc::dsl
