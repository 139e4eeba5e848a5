#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "itasc/runtime/properties.hpp"
#include "support.hpp"

namespace itasc::runtime {
namespace {

const char* kGood = R"(<?xml version="1.0" encoding="UTF-8"?>
<!DOCTYPE properties SYSTEM "cpf.dtd">
<properties>
  <simple name="num_axes" type="uint"><description>axes</description><value>3</value></simple>
  <struct name="max_vel" type="array">
    <description>per axis</description>
    <simple name="[0]" type="double"><value>0.1</value></simple>
    <simple name="[1]" type="double"><value>0.2</value></simple>
    <simple name="[2]" type="double"><value>0.3</value></simple>
  </struct>
  <simple name="relative" type="bool"><value>1</value></simple>
  <simple name="label" type="string"><value>pull it</value></simple>
</properties>
)";

std::vector<PropertySpec> generator_specs() {
  std::vector<PropertySpec> s;
  s.push_back(PropertySpec("num_axes", ValueType::Count).needed().at_least(1));
  s.push_back(PropertySpec("max_vel", ValueType::RealArray)
                  .needed()
                  .at_least(0)
                  .sized(ArraySize::by("num_axes")));
  s.push_back(PropertySpec("max_acc", ValueType::RealArray)
                  .default_to(0.5)
                  .at_least(0)
                  .sized(ArraySize::by("num_axes"))
                  .broadcasts());
  s.push_back(PropertySpec("relative", ValueType::Boolean));
  s.push_back(PropertySpec("label", ValueType::Text).default_to(std::string("x")));
  return s;
}

TEST(Cpf, ReadsSimpleAndArrayPropertiesWithTheirLines) {
  Diagnostics d;
  auto src = parse_cpf(kGood, "gen.cpf", "app.setpoint_generators[1].config[1]", d);
  ASSERT_TRUE(src) << itasc::testing::rendered(d);
  EXPECT_TRUE(d.empty());
  ASSERT_EQ(src->properties.size(), 4u);
  EXPECT_EQ(src->properties[0].name, "num_axes");
  EXPECT_EQ(src->properties[0].kind, PropertyNode::Kind::Integer);
  EXPECT_EQ(src->properties[0].integer, 3);
  EXPECT_EQ(src->properties[0].where.line, 4);
  EXPECT_EQ(src->properties[0].description, "axes");
  EXPECT_EQ(src->properties[1].kind, PropertyNode::Kind::Array);
  ASSERT_EQ(src->properties[1].children.size(), 3u);
  EXPECT_DOUBLE_EQ(src->properties[1].children[2].real, 0.3);
  EXPECT_EQ(src->properties[1].children[2].where.line, 9);
  EXPECT_TRUE(src->properties[2].boolean);
  EXPECT_EQ(src->properties[3].text, "pull it");
}

TEST(Cpf, CheckedConfigAppliesDefaultsOnlyToWhatWasNotWritten) {
  Diagnostics d;
  auto src = parse_cpf(kGood, "gen.cpf", "app.setpoint_generators[1].config[1]", d);
  ASSERT_TRUE(src);
  const auto specs = generator_specs();
  Config c = check_config(specs, std::span(&*src, 1), {}, "trajectory_generators::nAxesGeneratorPos",
                          "app.setpoint_generators[1]", d);
  EXPECT_TRUE(d.empty());
  EXPECT_EQ(c.integer("num_axes"), 3);
  ASSERT_EQ(c.reals("max_vel").size(), 3u);
  EXPECT_DOUBLE_EQ(c.reals("max_vel")[1], 0.2);
  ASSERT_EQ(c.reals("max_acc").size(), 3u);  // sized by num_axes, filled with the default
  EXPECT_DOUBLE_EQ(c.reals("max_acc")[0], 0.5);
  EXPECT_FALSE(c.given("max_acc"));
  EXPECT_TRUE(c.boolean("relative"));
  EXPECT_EQ(c.find("max_vel")->where.line, 5);
}

TEST(Cpf, UnknownPropertyHasDidYouMeanAndTheLine) {
  const char* text = R"(<properties>
  <simple name="num_axes" type="uint"><value>1</value></simple>
  <struct name="max_vel" type="array"><simple name="[0]" type="double"><value>1</value></simple></struct>
  <simple name="max_accc" type="double"><value>1</value></simple>
</properties>)";
  Diagnostics d;
  auto src = parse_cpf(text, "g.cpf", "app.setpoint_generators[1].config[1]", d);
  ASSERT_TRUE(src);
  const auto specs = generator_specs();
  check_config(specs, std::span(&*src, 1), {}, "trajectory_generators::nAxesGeneratorPos",
               "app.setpoint_generators[1]", d);
  ASSERT_EQ(d.size(), 1u);
  const Diagnostic& x = d.items()[0];
  EXPECT_EQ(format_line(x),
            "g.cpf:4: err@ app.setpoint_generators[1].config[1].max_accc: unknown property "
            "'max_accc' for trajectory_generators::nAxesGeneratorPos");
  EXPECT_EQ(x.help, "did you mean 'max_acc'?");
}

TEST(Cpf, IllTypedValueIsAnErrorNotADefault) {
  const char* text = R"(<properties>
  <simple name="num_axes" type="uint"><value>2</value></simple>
  <simple name="max_vel" type="double"><value>1</value></simple>
  <simple name="relative" type="string"><value>yes</value></simple>
</properties>)";
  Diagnostics d;
  auto src = parse_cpf(text, "g.cpf", "p.config[1]", d);
  ASSERT_TRUE(src);
  const auto specs = generator_specs();
  Config c = check_config(specs, std::span(&*src, 1), {}, "T", "p", d);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(format_line(d.items()[0]),
            "g.cpf:4: err@ p.config[1].relative: property 'relative': expected a bool but got a "
            "string");
  EXPECT_EQ(format_line(d.items()[1]),
            "g.cpf:3: err@ p.config[1].max_vel: property 'max_vel': expected an array of double "
            "of size 2 but got a double");
  EXPECT_EQ(c.find("relative"), nullptr);  // no silent default for what was written wrong
}

TEST(Cpf, WrongArraySizeNamesTheExpectedSizeAndWhy) {
  const char* text = R"(<properties>
  <simple name="num_axes" type="uint"><value>2</value></simple>
  <struct name="max_vel" type="array">
    <simple name="[0]" type="double"><value>1</value></simple>
  </struct>
</properties>)";
  Diagnostics d;
  auto src = parse_cpf(text, "g.cpf", "p.config[1]", d);
  ASSERT_TRUE(src);
  const auto specs = generator_specs();
  check_config(specs, std::span(&*src, 1), {}, "T", "p", d);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(format_line(d.items()[0]),
            "g.cpf:3: err@ p.config[1].max_vel: property 'max_vel': array of 1 values, expected 2 "
            "(property num_axes)");
}

TEST(Cpf, MissingRequiredPropertyAndOutOfRange) {
  const char* text = R"(<properties>
  <simple name="num_axes" type="uint"><value>0</value></simple>
</properties>)";
  Diagnostics d;
  auto src = parse_cpf(text, "g.cpf", "p.config[1]", d);
  ASSERT_TRUE(src);
  const auto specs = generator_specs();
  check_config(specs, std::span(&*src, 1), {}, "T", "p", d);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(format_line(d.items()[0]),
            "g.cpf:2: err@ p.config[1].num_axes: property 'num_axes': number value=0 beneath min=1");
  EXPECT_EQ(format_line(d.items()[1]),
            "g.cpf:1: err@ p: missing required property 'max_vel' (array of double) of T");
}

TEST(Cpf, SizesFromTheDeploymentContext) {
  std::vector<PropertySpec> specs{PropertySpec("K_p", ValueType::RealArray)
                                      .default_to(1.0)
                                      .sized(ArraySize::by("n_outputs"))
                                      .broadcasts()};
  PropertySource inline_table;
  inline_table.origin = "inline table";
  inline_table.model_path = "app.itasc.tasks[1].cc.config[2]";
  PropertyNode kp;
  kp.name = "K_p";
  kp.type = "number";
  kp.kind = PropertyNode::Kind::Real;
  kp.real = 4.0;
  kp.where = {"tasks.lua", 12, 0};
  inline_table.properties.push_back(kp);
  SizeContext sizes;
  sizes.set("n_outputs", 6);
  Diagnostics d;
  Config c = check_config(specs, std::span(&inline_table, 1), sizes, "iTaSC::CC_sixDof_pff",
                          "app.itasc.tasks[1].cc", d);
  EXPECT_TRUE(d.empty());
  ASSERT_EQ(c.reals("K_p").size(), 6u);  // one scalar written for all six outputs
  EXPECT_DOUBLE_EQ(c.reals("K_p")[5], 4.0);
}

TEST(Cpf, LaterSourceOverridesAndDuplicatesInOneSourceAreErrors) {
  const char* a = R"(<properties>
  <simple name="label" type="string"><value>a</value></simple>
</properties>)";
  const char* b = R"(<properties>
  <simple name="label" type="string"><value>b</value></simple>
  <simple name="label" type="string"><value>c</value></simple>
</properties>)";
  Diagnostics d;
  std::vector<PropertySource> srcs{*parse_cpf(a, "a.cpf", "p.config[1]", d),
                                   *parse_cpf(b, "b.cpf", "p.config[2]", d)};
  std::vector<PropertySpec> specs{PropertySpec("label", ValueType::Text)};
  Config c = check_config(specs, srcs, {}, "T", "p", d);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(format_line(d.items()[0]),
            "b.cpf:3: err@ p.config[2].label: property 'label' set twice (first at line 2)");
  EXPECT_EQ(c.text("label"), "c");
}

TEST(Cpf, MalformedXmlAndBadValuesAreLocated) {
  Diagnostics d;
  EXPECT_FALSE(parse_cpf("<properties>\n<simple name='x' type='double'>\n</properties>", "bad.cpf",
                         "p.config[1]", d));
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d.items()[0].where.file, "bad.cpf");
  EXPECT_GT(d.items()[0].where.line, 0);

  Diagnostics d2;
  auto src = parse_cpf(
      "<properties>\n  <simple name='x' type='double'><value>1.5x</value></simple>\n"
      "  <simple name='y' type='quaternion'><value>1</value></simple>\n</properties>",
      "v.cpf", "p.config[1]", d2);
  ASSERT_TRUE(src);
  ASSERT_EQ(d2.size(), 2u);
  EXPECT_EQ(format_line(d2.items()[0]),
            "v.cpf:2: err@ p.config[1].x: value '1.5x' of property 'x' is not a double");
  EXPECT_EQ(format_line(d2.items()[1]),
            "v.cpf:3: err@ p.config[1].y: unknown property type 'quaternion' of property 'y'");

  Diagnostics d3;
  EXPECT_FALSE(read_cpf("tests/runtime/data/does_not_exist.cpf", "p.config[1]", d3));
  ASSERT_EQ(d3.size(), 1u);
  EXPECT_EQ(d3.items()[0].message,
            "non-existing configuration file tests/runtime/data/does_not_exist.cpf");
}

TEST(Cpf, ChoicesAndElementTypes) {
  std::vector<PropertySpec> specs{
      PropertySpec("chain", ValueType::TextArray)
          .needed()
          .sized(ArraySize::of(6))
          .one_of({"TransX", "TransY", "TransZ", "RotX", "RotY", "RotZ"})};
  const char* text = R"(<properties>
  <struct name="chain" type="strings">
    <simple name="0" type="string"><value>TransZ</value></simple>
    <simple name="1" type="string"><value>RotZ</value></simple>
    <simple name="2" type="string"><value>TransX</value></simple>
    <simple name="3" type="string"><value>RotX</value></simple>
    <simple name="4" type="string"><value>RotY</value></simple>
    <simple name="5" type="string"><value>RotZZ</value></simple>
  </struct>
</properties>)";
  Diagnostics d;
  auto src = parse_cpf(text, "vkc.cpf", "t.vkc.config[1]", d);
  ASSERT_TRUE(src);
  check_config(specs, std::span(&*src, 1), {}, "iTaSC::VKC_sixDof", "t.vkc", d);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(format_line(d.items()[0]),
            "vkc.cpf:8: err@ t.vkc.config[1].chain: property 'chain' element [6]: invalid enum "
            "value: RotZZ (valid: TransX, TransY, TransZ, RotX, RotY, RotZ)");
  EXPECT_EQ(d.items()[0].help, "did you mean 'RotZ'?");
}

}  // namespace
}  // namespace itasc::runtime
