// The uMF-style specs on hand-built value trees: every message verbatim, every violation
// collected, paths as the paper prints them.
#include <gtest/gtest.h>

#pragma GCC diagnostic ignored "-Wmissing-field-initializers"

#include "itasc/meta/spec.hpp"

namespace itasc::meta {
namespace {

using dsl::Value;
using dsl::ValueKind;

Value str(std::string s) {
  Value v;
  v.kind = ValueKind::String;
  v.string = std::move(s);
  v.where = {"m.lua", 7, 3};
  return v;
}
Value num(double n, bool integer = false) {
  Value v;
  v.kind = ValueKind::Number;
  v.number = n;
  v.integer = integer;
  return v;
}
Value boolean(bool b) {
  Value v;
  v.kind = ValueKind::Boolean;
  v.boolean = b;
  return v;
}
Value table(std::string cls, std::vector<std::pair<std::string, Value>> fields,
            std::vector<Value> array = {}) {
  Value v;
  v.kind = ValueKind::Table;
  v.cls = std::move(cls);
  for (auto& [k, f] : fields) v.fields.push_back(dsl::Field{k, {"m.lua", 9, 1}, std::move(f)});
  v.array = std::move(array);
  return v;
}

std::vector<std::string> run(const Spec& s, const Value& v, const std::string& path = "app") {
  Diagnostics d;
  const bool ok = s.check(v, path, d);
  std::vector<std::string> out;
  for (const Diagnostic& x : d.items()) out.push_back(format_line(x) + (x.help.empty() ? "" : " | " + x.help));
  EXPECT_EQ(ok, !d.has_errors());
  return out;
}

using Lines = std::vector<std::string>;

TEST(Meta, Scalars) {
  EXPECT_EQ(run(*String(), str("x")), Lines{});
  EXPECT_EQ(run(*String(), num(3, true)), Lines{"err@ app: not a string but a number"});
  EXPECT_EQ(run(*Number(), str("x")), Lines{"m.lua:7: err@ app: not a number but a string"});
  EXPECT_EQ(run(*Number(), boolean(true)), Lines{"err@ app: not a number but a boolean"});
  EXPECT_EQ(run(*Bool(), str("yes")), Lines{"m.lua:7: err@ app: not a boolean but a string"});
  EXPECT_EQ(run(*Bool(), boolean(false)), Lines{});
  EXPECT_EQ(run(*Any(), Value{}), Lines{"err@ app: not a value but a nil"});
}

TEST(Meta, NumberBoundsPrintLikeLua) {
  const SpecPtr n = Number({.min = 0.0, .max = 10.0});
  EXPECT_EQ(run(*n, num(-1.0)), Lines{"err@ app: number value=-1.0 beneath min=0"});
  EXPECT_EQ(run(*n, num(-1, true)), Lines{"err@ app: number value=-1 beneath min=0"});
  EXPECT_EQ(run(*n, num(10.5)), Lines{"err@ app: number value=10.5 above max=10"});
  EXPECT_EQ(run(*n, num(10.0)), Lines{});
  EXPECT_EQ(run(*Number({.min = 0.5}), num(0.25)),
            Lines{"err@ app: number value=0.25 beneath min=0.5"});
}

TEST(Meta, EnumListsTheValidValuesAndSuggests) {
  const SpecPtr e = Enum({"TransX", "RotX"});
  EXPECT_EQ(run(*e, str("RotX")), Lines{});
  EXPECT_EQ(run(*e, str("RotW")),
            Lines{"m.lua:7: err@ app: invalid enum value: RotW (valid: TransX, RotX) | did you mean 'RotX'?"});
  EXPECT_EQ(run(*e, str("Banana")), Lines{"m.lua:7: err@ app: invalid enum value: Banana (valid: TransX, RotX)"});
  EXPECT_EQ(run(*e, num(1, true)), Lines{"err@ app: not a string but a number"});
}

TEST(Meta, SealedDictReportsIllegalFieldsThenMissingOnes) {
  const SpecPtr task = Object("Task", {.dict = {{"name", String()}, {"uri", String()}},
                                       .sealed = Sealed::Both,
                                       .optional = {"uri"}});
  EXPECT_EQ(run(*task, table("Task", {{"ame", str("pull_drawer_handle")}}), "app.itasc.tasks[1]"),
            (Lines{"m.lua:9: err@ app.itasc.tasks[1].ame: illegal field 'ame' in sealed dict (value: "
                   "pull_drawer_handle) | did you mean 'name'?",
                   "err@ app.itasc.tasks[1]: non-optional field 'name' missing"}));
  EXPECT_EQ(run(*task, table("Task", {{"name", str("a")}})), Lines{});
  // A table value is described by its constructor.
  EXPECT_EQ(run(*task, table("Task", {{"name", str("a")}, {"zzz", table("FSM", {})}})),
            Lines{"m.lua:9: err@ app.zzz: illegal field 'zzz' in sealed dict (value: FSM{...})"});
}

TEST(Meta, UnsealedDictAcceptsUnknownFieldsButChecksKnownOnes) {
  const SpecPtr t = Table({.dict = {{"gain", Number()}}, .optional = {"gain"}});
  EXPECT_EQ(run(*t, table("", {{"anything", str("x")}})), Lines{});
  EXPECT_EQ(run(*t, table("", {{"gain", str("x")}})),
            Lines{"m.lua:7: err@ app.gain: not a number but a string"});
}

TEST(Meta, ArrayEntriesPickTheirSpecAndCollectEveryError) {
  const SpecPtr list = Table({.array = {String(), Table({})}, .sealed = Sealed::Both});
  EXPECT_EQ(run(*list, table("", {}, {str("a"), table("", {})})), Lines{});
  EXPECT_EQ(run(*list, table("", {}, {str("a"), num(2, true), boolean(true)})),
            (Lines{"err@ app: illegal array entry #2 | expected a string or a table {...}, got a number",
                   "err@ app: illegal array entry #3 | expected a string or a table {...}, got a boolean"}));
  // One entry spec: its own findings are reported at the entry's path.
  const SpecPtr robots = Table(
      {.array = {Object("Robot", {.dict = {{"name", String()}}, .sealed = Sealed::Both})},
       .sealed = Sealed::Both});
  EXPECT_EQ(run(*robots, table("", {}, {table("Robot", {{"name", num(1, true)}}), table("Object", {})}),
                "app.itasc.robots"),
            (Lines{"err@ app.itasc.robots[1].name: not a string but a number",
                   "err@ app.itasc.robots[2]: not a Robot but an Object | write Robot{...}"}));
  // A dict-only sealed table admits no positional entries.
  const SpecPtr dict = Table({.dict = {{"a", String()}}, .sealed = Sealed::Both, .optional = {"a"}});
  EXPECT_EQ(run(*dict, table("", {}, {str("x")})), Lines{"m.lua:7: err@ app: illegal array entry #1"});
}

TEST(Meta, ObjectWantsItsConstructor) {
  const SpecPtr frame = Object("Frame", {});
  EXPECT_EQ(run(*frame, table("", {})), Lines{"err@ app: not a Frame but a plain table | write Frame{...}"});
  EXPECT_EQ(run(*frame, str("world")), Lines{"m.lua:7: err@ app: not a Frame but a string | write Frame{...}"});
  EXPECT_EQ(run(*frame, table("Frame", {})), Lines{});
}

TEST(Meta, PostcheckRunsOnlyOnACleanTable) {
  int calls = 0;
  const SpecPtr t = Table({.dict = {{"n", Number()}},
                           .sealed = Sealed::Both,
                           .postcheck = [&](const Value& v, const std::string& p, Diagnostics& d) {
                             ++calls;
                             if (v.get("n")->number > 1) d.error(p, "too big");
                           }});
  EXPECT_EQ(run(*t, table("", {{"n", str("x")}})), Lines{"m.lua:7: err@ app.n: not a number but a string"});
  EXPECT_EQ(calls, 0);
  EXPECT_EQ(run(*t, table("", {{"n", num(2, true)}})), Lines{"err@ app: too big"});
  EXPECT_EQ(calls, 1);
}

TEST(Meta, Paths) {
  EXPECT_EQ(join("app", "itasc"), "app.itasc");
  EXPECT_EQ(join("", "x"), "x");
  EXPECT_EQ(index("app.itasc.tasks", 0), "app.itasc.tasks[1]");
}

}  // namespace
}  // namespace itasc::meta
