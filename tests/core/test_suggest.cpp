#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "itasc/core/suggest.hpp"

namespace itasc {
namespace {

TEST(Suggest, EditDistance) {
  EXPECT_EQ(edit_distance("ame", "name"), 1u);
  EXPECT_EQ(edit_distance("nmae", "name"), 1u);  // transposition
  EXPECT_EQ(edit_distance("", "abc"), 3u);
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
}

TEST(Suggest, ClosestFieldForThePapersTypo) {
  const std::vector<std::string> fields{"name", "uri", "dsl_version", "vkc", "cc", "fsm"};
  EXPECT_EQ(did_you_mean("ame", fields), "did you mean 'name'?");
  EXPECT_EQ(did_you_mean("zzzzzz", fields), "");
}

TEST(Suggest, TypeNames) {
  const std::vector<std::string> types{"iTaSC::CC_sixDof_pff", "iTaSC::VKC_sixDof",
                                       "iTaSC::pr2Robot"};
  EXPECT_EQ(closest_match("iTaSC::pr3Robot", types), std::optional<std::string>("iTaSC::pr2Robot"));
}

}  // namespace
}  // namespace itasc
