// Robustness of the kinematics layer against sizes and numbers a hostile or careless URDF holds:
// a chain of 20 000 links loads in memory linear in its depth (every frame used to store its
// whole ancestry: GBs), and an axis whose squared norm overflows is normalised, not zeroed.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <sstream>
#include <string>

#include "alloc_counter.hpp"
#include "itasc/kinematics/model.hpp"

namespace itasc::kinematics {
namespace {

using Matrix6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;

// Links l0 ... l<n>; joint i turns l<i+1> about x, 1 cm above l<i>.
std::string chain_urdf(int n) {
  std::ostringstream x;
  x << "<robot name=\"chain\">\n";
  for (int i = 0; i <= n; ++i) x << "<link name=\"l" << i << "\"/>\n";
  for (int i = 0; i < n; ++i) {
    x << "<joint name=\"j" << i << "\" type=\"revolute\"><parent link=\"l" << i
      << "\"/><child link=\"l" << i + 1
      << "\"/><origin xyz=\"0 0 0.01\"/><axis xyz=\"1 0 0\"/>"
         "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n";
  }
  x << "</robot>\n";
  return x.str();
}

constexpr int kDepth = 20000;

TEST(DeepChain, TwentyThousandLinksLoadAndEvaluateExactly) {
  Diagnostics diags;
  const auto m = load_urdf_string(chain_urdf(kDepth), diags, {}, "chain.urdf");
  ASSERT_TRUE(m.has_value());
  ASSERT_EQ(m->nq(), kDepth);
  const int tip = *m->frame_index("l20000");
  const std::vector<int> support = m->frame_support(tip);
  ASSERT_EQ(support.size(), static_cast<std::size_t>(kDepth));
  for (int i = 0; i < kDepth; ++i) ASSERT_EQ(support[static_cast<std::size_t>(i)], i);
  EXPECT_EQ(m->frame_motion(tip), kDepth - 1);
  EXPECT_EQ(m->frame_motion(0), -1);
  EXPECT_TRUE(m->frame_support(0).empty());

  // At q = 0 the chain is straight up: the tip at z = n cm; joint i (at z = (i+1) cm) moves it
  // with x cross (0, 0, (n - i - 1) cm) = (0, -(n - i - 1) cm, 0) and turns it about x.
  Data d(*m);
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(kDepth);
  Matrix6X J(6, kDepth);
  Eigen::Isometry3d T;
  itasc::testing::AllocationCounter counter;
  ASSERT_TRUE(frame_pose_jacobian(*m, d, q, tip, T, J).ok());
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_NEAR(T.translation().z(), kDepth * 0.01, 1e-9);
  EXPECT_NEAR(T.translation().head<2>().norm(), 0.0, 1e-12);
  for (int i : {0, 1, kDepth / 2, kDepth - 1}) {
    Eigen::Matrix<double, 6, 1> expected;
    expected << 0, -(kDepth - i - 1) * 0.01, 0, 1, 0, 0;
    EXPECT_LT((J.col(i) - expected).norm(), 1e-9) << "column " << i;
  }
  // The whole-model path agrees.
  Matrix6X J2(6, kDepth);
  ASSERT_TRUE(forward_kinematics(*m, d, q).ok());
  ASSERT_TRUE(frame_jacobian(*m, d, tip, J2).ok());
  EXPECT_LT((J - J2).norm(), 1e-9);
}

// Peak memory of loading the chain, measured in a child process. The old layout stored
// 1 + 2 + ... + n ancestor entries (800 MB for n = 20 000, twice that while building).
TEST(DeepChain, MemoryIsLinearInTheDepth) {
#if defined(__SANITIZE_ADDRESS__) || defined(ITASC_SANITIZE)
  GTEST_SKIP() << "the sanitizer's shadow memory makes the resident size meaningless";
#endif
  const std::string xml = chain_urdf(kDepth);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    Diagnostics diags;
    const auto m = load_urdf_string(xml, diags, {}, "chain.urdf");
    _exit(m && m->nq() == kDepth ? 0 : 1);
  }
  int status = 0;
  rusage usage{};
  ASSERT_EQ(wait4(child, &status, 0, &usage), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  // ru_maxrss is in KiB; the parent's pages (the test binary, the XML) are shared into it.
  EXPECT_LT(usage.ru_maxrss, 400 * 1024) << "peak resident size " << usage.ru_maxrss << " KiB";
}

std::string one_joint(const std::string& axis) {
  return "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/>"
         "<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>"
         "<origin xyz=\"0 0.3 0\"/><axis xyz=\"" +
         axis + "\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint></robot>";
}

TEST(HugeAxis, IsNormalisedNotZeroed) {
  // 1e155 squared overflows to infinity: normalized() gave (0, 0, 0), a joint that moved nothing.
  struct Case {
    const char* xyz;
    Eigen::Vector3d unit;
  };
  for (const Case& c :
       {Case{"1e155 0 0", Eigen::Vector3d::UnitX()}, Case{"0 0 -1e200", -Eigen::Vector3d::UnitZ()},
        Case{"1e308 1e308 0", Eigen::Vector3d(1, 1, 0).normalized()}}) {
    Diagnostics diags;
    const auto m = load_urdf_string(one_joint(c.xyz), diags, {}, "axis.urdf");
    ASSERT_TRUE(m.has_value()) << c.xyz;
    EXPECT_LT((m->q_joint(0).axis - c.unit).norm(), 1e-15) << c.xyz;
    // The same Jacobian as the unit axis written out.
    std::ostringstream unit;
    unit.precision(17);
    unit << c.unit.x() << " " << c.unit.y() << " " << c.unit.z();
    const auto ref = load_urdf_string(one_joint(unit.str()), diags, {}, "unit.urdf");
    ASSERT_TRUE(ref.has_value());
    Data d(*m), dr(*ref);
    const Eigen::VectorXd q = Eigen::VectorXd::Constant(1, 0.4);
    Matrix6X J(6, 1), Jr(6, 1);
    Eigen::Isometry3d T, Tr;
    ASSERT_TRUE(frame_pose_jacobian(*m, d, q, 1, T, J).ok());
    ASSERT_TRUE(frame_pose_jacobian(*ref, dr, q, 1, Tr, Jr).ok());
    EXPECT_LT((J - Jr).norm(), 1e-12) << c.xyz;
    EXPECT_LT((T.matrix() - Tr.matrix()).norm(), 1e-12) << c.xyz;
    EXPECT_GT(J.col(0).tail<3>().norm(), 0.99) << c.xyz;
  }
}

TEST(HugeAxis, AVanishingAxisIsStillZero) {
  Diagnostics diags;
  EXPECT_FALSE(load_urdf_string(one_joint("1e-200 0 0"), diags, {}, "axis.urdf").has_value());
  ASSERT_EQ(diags.size(), 1u);
  EXPECT_EQ(format_line(diags.items()[0]),
            "axis.urdf:1: err@ joint[j].axis: axis is zero: '1e-200 0 0'");
}

TEST(ScratchOfAnotherModel, IsASizeErrorNotAnOverrun) {
  Diagnostics diags;
  const auto big = load_urdf_string(chain_urdf(5), diags, {}, "big.urdf");
  const auto small = load_urdf_string(chain_urdf(2), diags, {}, "small.urdf");
  ASSERT_TRUE(big && small);
  Data d(*small);
  Matrix6X J(6, 5);
  Eigen::Isometry3d T;
  const Result r = frame_pose_jacobian(*big, d, Eigen::VectorXd::Zero(5), 5, T, J);
  EXPECT_EQ(r.status, Status::WrongSize);
  EXPECT_EQ(describe(r), "wrong size: expected 5, got 2");
}

// Found by fuzz_urdf (fuzz/regressions/urdf/bare-ampersand-in-joint-name.urdf): tinyxml2 reads
// a bare '&' in a name as text, urdfdom's parser does not, and the joint was then missing from
// urdfdom's view (a null dereference).
TEST(ParsersDisagree, ABareAmpersandIsADiagnosticNotACrash) {
  const std::string xml =
      "<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n"
      "<joint name=\"j&\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>\n"
      "</robot>\n";
  Diagnostics diags;
  EXPECT_FALSE(load_urdf_string(xml, diags, {}, "amp.urdf").has_value());
  std::string text;
  for (const Diagnostic& d : diags.items()) text += format_line(d) + "\n";
  EXPECT_EQ(text,
            "amp.urdf:4: err@ joint[j&]: joint 'j&' reads differently in urdfdom: urdfdom sees no "
            "joint of that name\n");
}

}  // namespace
}  // namespace itasc::kinematics
