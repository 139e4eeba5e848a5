// Model checks of FSM files, with their exact diagnostics; the lifecycle library; `itasc fsm`.
#include <gtest/gtest.h>

#include "fsm_fixture.hpp"

namespace itasc::fsm {
namespace {

using testing::FsmTest;

TEST_F(FsmTest, UnknownTargetSaysWhereAndSuggests) {
  auto c = load("typo.lua", R"(return rfsm.state {
  hello = rfsm.state{},
  world = rfsm.state{},
  rfsm.transition{ src = 'initial', tgt = 'hello' },
  rfsm.transition{ src = 'hello', tgt = 'wrold', events = {'e_done'} },
}
)");
  EXPECT_EQ(c, nullptr);
  ASSERT_EQ(diags.size(), 1u) << diag_lines();
  EXPECT_EQ(format_line(diags.items()[0]),
            dir_ + "/typo.lua:5: err@ root[2].tgt: unknown target state 'wrold': no state 'wrold' in root");
  EXPECT_EQ(diags.items()[0].help, "did you mean 'world'?");
}

}  // namespace
}  // namespace itasc::fsm
