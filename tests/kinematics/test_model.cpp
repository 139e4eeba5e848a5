// Robot models from URDF: frames and Jacobians checked against Orocos KDL on the same files,
// against finite differences, allocation-free evaluation, and the diagnostics of bad URDFs.
#include <gtest/gtest.h>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/tree.hpp>
#include <kdl/treefksolverpos_recursive.hpp>
#include <kdl/treejnttojacsolver.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "alloc_counter.hpp"
#include "itasc/core/source.hpp"
#include "itasc/kinematics/model.hpp"
#include "itasc/kinematics/urdf_files.hpp"
#include "itasc/runtime/registry.hpp"

namespace itasc::kinematics {
namespace {

using Matrix6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;

// The robots and objects the registry ships URDFs for (the one list of types).
std::vector<const runtime::ComponentType*> shipped_models() {
  std::vector<const runtime::ComponentType*> out;
  for (const runtime::ComponentType& t : runtime::builtin_registry().types()) {
    if (!t.urdf.empty()) out.push_back(&t);
  }
  return out;
}

// The shipped URDF of a type (its name or an alias), as a model gets it.
std::optional<std::string> shipped_urdf_for_type(std::string_view type) {
  const runtime::ComponentType* t = runtime::builtin_registry().find(type);
  if (t == nullptr) return std::nullopt;
  return urdf_for_entity(t->urdf, std::nullopt, "");
}

KinematicModel load_shipped(std::string_view type) {
  Diagnostics diags;
  const auto path = shipped_urdf_for_type(type);
  EXPECT_TRUE(path.has_value()) << type;
  const runtime::ComponentType* s = runtime::builtin_registry().find(type);
  UrdfOptions opt;
  opt.controlled = s != nullptr && s->kind == model::ComponentKind::Robot;
  auto m = load_urdf_file(*path, diags, opt);
  std::ostringstream text;
  render_text(text, diags);
  EXPECT_TRUE(m.has_value()) << text.str();
  EXPECT_TRUE(diags.empty()) << text.str();
  return std::move(*m);
}

// A random configuration within the joint limits (continuous joints in [-pi, pi]).
Eigen::VectorXd random_q(const KinematicModel& m, std::mt19937& rng) {
  Eigen::VectorXd q(m.nq());
  for (int i = 0; i < m.nq(); ++i) {
    double lo = m.lower_limits()[i], hi = m.upper_limits()[i];
    if (!std::isfinite(lo)) lo = -M_PI;
    if (!std::isfinite(hi)) hi = M_PI;
    q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return q;
}

Eigen::Isometry3d to_eigen(const KDL::Frame& f) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = f.M(r, c);
    T.translation()[r] = f.p[r];
  }
  return T;
}

TEST(ShippedRobots, LoadWithTheirJointCounts) {
  EXPECT_EQ(load_shipped("iTaSC::pr2Robot").nq(), 17);  // torso + 2 x 7 + head pan/tilt
  EXPECT_EQ(load_shipped("itasc::youBot").nq(), 8);     // x, y, yaw + 5 arm joints
  EXPECT_EQ(load_shipped("itasc::panda").nq(), 7);
  const KinematicModel cupboard = load_shipped("itasc::Cupboard");
  ASSERT_EQ(cupboard.nq(), 2);  // the drawer's slide, the door's hinge
  EXPECT_FALSE(cupboard.q_joint(0).controlled);
  EXPECT_EQ(cupboard.q_joint(0).type, JointType::Prismatic);
  EXPECT_EQ(cupboard.q_joint(1).type, JointType::Revolute);
  EXPECT_EQ(cupboard.lower_limits()[0], 0.0);
  EXPECT_EQ(cupboard.upper_limits()[0], 0.45);
  EXPECT_TRUE(cupboard.frame_index("handle").has_value());
  const KinematicModel fixed = load_shipped("iTaSC::FixedObject");
  EXPECT_EQ(fixed.nq(), 0);
  EXPECT_EQ(fixed.frame_names(), std::vector<std::string>{"handle"});
}

TEST(ShippedRobots, Pr2LimitsFollowThePublishedDescription) {
  const KinematicModel m = load_shipped("iTaSC::pr2Robot");
  const auto joint = [&](const char* n) { return m.joints()[*m.joint_index(n)]; };
  // reflect = -1 on the right: pan in [-pi/4 - 1.5, -pi/4 + 1.5], roll in [-3.9, 0.8].
  EXPECT_DOUBLE_EQ(joint("r_shoulder_pan_joint").lower, -M_PI / 4 - 1.5);
  EXPECT_DOUBLE_EQ(joint("r_shoulder_pan_joint").upper, -M_PI / 4 + 1.5);
  EXPECT_DOUBLE_EQ(joint("l_shoulder_pan_joint").upper, M_PI / 4 + 1.5);
  EXPECT_DOUBLE_EQ(joint("r_upper_arm_roll_joint").lower, -3.9);
  EXPECT_DOUBLE_EQ(joint("l_upper_arm_roll_joint").upper, 3.9);
  // VELOCITY_LIMIT_SCALE = 0.6.
  EXPECT_DOUBLE_EQ(joint("r_elbow_flex_joint").velocity_limit, 0.6 * 5.5);
  EXPECT_EQ(joint("r_forearm_roll_joint").type, JointType::Continuous);
  EXPECT_TRUE(std::isinf(joint("r_forearm_roll_joint").upper));
  EXPECT_EQ(joint("torso_lift_joint").type, JointType::Prismatic);
  EXPECT_TRUE(joint("torso_lift_joint").controlled);
}

struct ChainCase {
  const char* type;
  const char* tip;
};

class KdlComparison : public ::testing::TestWithParam<ChainCase> {};

// Frames and Jacobians against KDL's recursive solvers on the chain root -> tip of the same URDF.
TEST_P(KdlComparison, FramesAndJacobiansMatchKdl) {
  const ChainCase c = GetParam();
  const KinematicModel m = load_shipped(c.type);
  KDL::Tree tree;
  ASSERT_TRUE(kdl_parser::treeFromFile(*shipped_urdf_for_type(c.type), tree));
  KDL::Chain chain;
  ASSERT_TRUE(tree.getChain(m.links()[0].name, c.tip, chain));
  std::vector<int> q_of_kdl;  // our q index of each KDL chain joint
  for (unsigned s = 0; s < chain.getNrOfSegments(); ++s) {
    const KDL::Joint& j = chain.getSegment(s).getJoint();
    if (j.getType() == KDL::Joint::None) continue;
    const auto ji = m.joint_index(j.getName());
    ASSERT_TRUE(ji.has_value()) << j.getName();
    q_of_kdl.push_back(m.joints()[*ji].q_index);
  }
  const int frame = *m.frame_index(c.tip);
  ASSERT_EQ(m.frame_support(frame).size(), q_of_kdl.size());

  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainJntToJacSolver jac(chain);
  KDL::JntArray kq(chain.getNrOfJoints());
  KDL::Frame kf;
  KDL::Jacobian kj(chain.getNrOfJoints());
  Data data(m);
  Data data_fast(m);
  Matrix6X J(6, m.nq()), Jfast(6, m.nq());
  Eigen::Isometry3d pose;
  std::mt19937 rng(12345);
  double worst = 0.0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Eigen::VectorXd q = random_q(m, rng);
    for (std::size_t k = 0; k < q_of_kdl.size(); ++k) kq(static_cast<unsigned>(k)) = q[q_of_kdl[k]];
    ASSERT_GE(fk.JntToCart(kq, kf), 0);
    ASSERT_GE(jac.JntToJac(kq, kj), 0);
    ASSERT_TRUE(forward_kinematics(m, data, q).ok());
    ASSERT_TRUE(frame_jacobian(m, data, frame, J).ok());
    ASSERT_TRUE(frame_pose_jacobian(m, data_fast, q, frame, pose, Jfast).ok());
    const Eigen::Isometry3d ref = to_eigen(kf);
    worst = std::max(worst, (frame_pose(data, frame).matrix() - ref.matrix()).cwiseAbs().maxCoeff());
    worst = std::max(worst, (pose.matrix() - ref.matrix()).cwiseAbs().maxCoeff());
    Matrix6X expected = Matrix6X::Zero(6, m.nq());
    for (std::size_t k = 0; k < q_of_kdl.size(); ++k)
      for (int r = 0; r < 6; ++r) expected(r, q_of_kdl[k]) = kj(static_cast<unsigned>(r), static_cast<unsigned>(k));
    worst = std::max(worst, (J - expected).cwiseAbs().maxCoeff());
    worst = std::max(worst, (Jfast - expected).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-12) << c.type << " -> " << c.tip;
}

INSTANTIATE_TEST_SUITE_P(
    AllShipped, KdlComparison,
    ::testing::Values(ChainCase{"iTaSC::pr2Robot", "r_gripper_tool_frame"},
                      ChainCase{"iTaSC::pr2Robot", "l_gripper_tool_frame"},
                      ChainCase{"iTaSC::pr2Robot", "r_elbow_flex_link"},
                      ChainCase{"iTaSC::pr2Robot", "torso_lift_link"},
                      ChainCase{"iTaSC::pr2Robot", "head_plate_frame"},
                      ChainCase{"itasc::youBot", "pen"}, ChainCase{"itasc::youBot", "arm_link_3"},
                      ChainCase{"itasc::panda", "panda_hand_tcp"},
                      ChainCase{"itasc::panda", "panda_link4"},
                      ChainCase{"itasc::Cupboard", "handle"}),
    [](const auto& info) {
      std::string n = std::string(info.param.type) + "_" + info.param.tip;
      for (char& ch : n)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      return n;
    });

// Every frame of a model against KDL's tree solvers (TreeFkSolverPos_recursive,
// TreeJntToJacSolver): all links of the shipped robots, and seeded random trees with rotated
// origins, arbitrary unit axes (the general rotation path) and every joint type.
void compare_every_frame_with_kdl(const KinematicModel& m, const std::string& xml, int configs, unsigned seed) {
  KDL::Tree tree;
  ASSERT_TRUE(kdl_parser::treeFromString(xml, tree));
  ASSERT_EQ(static_cast<int>(tree.getNrOfJoints()), m.nq());
  std::vector<int> q_of_kdl(tree.getNrOfJoints(), -1);
  for (const auto& [name, element] : tree.getSegments()) {
    const KDL::Joint& j = GetTreeElementSegment(element).getJoint();
    if (j.getType() == KDL::Joint::None) continue;
    q_of_kdl[GetTreeElementQNr(element)] = m.joints()[*m.joint_index(j.getName())].q_index;
  }
  for (std::size_t k = 0; k < q_of_kdl.size(); ++k) ASSERT_GE(q_of_kdl[k], 0) << m.name() << " KDL q" << k;
  KDL::TreeFkSolverPos_recursive fk(tree);
  KDL::TreeJntToJacSolver jac(tree);
  Data data(m);
  Matrix6X J(6, m.nq());
  std::mt19937 rng(seed);
  double worst = 0.0;
  for (int trial = 0; trial < configs; ++trial) {
    const Eigen::VectorXd q = random_q(m, rng);
    KDL::JntArray kq(tree.getNrOfJoints());
    for (std::size_t k = 0; k < q_of_kdl.size(); ++k) kq(static_cast<unsigned>(k)) = q[q_of_kdl[k]];
    ASSERT_TRUE(forward_kinematics(m, data, q).ok());
    for (int f = 0; f < m.num_frames(); ++f) {
      const std::string& name = m.links()[f].name;
      KDL::Frame kf;
      ASSERT_GE(fk.JntToCart(kq, kf, name), 0) << name;
      worst = std::max(worst, (frame_pose(data, f).matrix() - to_eigen(kf).matrix()).cwiseAbs().maxCoeff());
      if (f == 0) continue;  // KDL has no Jacobian for the root segment
      KDL::Jacobian kj(tree.getNrOfJoints());
      ASSERT_GE(jac.JntToJac(kq, kj, name), 0) << name;
      ASSERT_TRUE(frame_jacobian(m, data, f, J).ok());
      for (std::size_t k = 0; k < q_of_kdl.size(); ++k)
        for (int r = 0; r < 6; ++r)
          worst = std::max(worst, std::abs(J(r, q_of_kdl[k]) - kj(static_cast<unsigned>(r), static_cast<unsigned>(k))));
    }
  }
  EXPECT_LT(worst, 1e-12) << m.name();
}

TEST(KdlTree, EveryFrameOfEveryShippedRobot) {
  for (const runtime::ComponentType* s : shipped_models()) {
    const KinematicModel m = load_shipped(s->name);
    if (m.nq() == 0) continue;  // KDL's tree solvers index q even for joint-less trees
    compare_every_frame_with_kdl(m, *read_file(*shipped_urdf_for_type(s->name)), 300, 21);
  }
}

std::string random_tree_urdf(std::mt19937& rng, int links) {
  std::uniform_real_distribution<double> u(-1, 1), angle(-M_PI, M_PI);
  std::ostringstream x;
  x.precision(17);
  x << "<robot name=\"random\">\n";
  for (int l = 0; l < links; ++l) x << "  <link name=\"l" << l << "\"/>\n";
  const char* types[] = {"revolute", "continuous", "prismatic", "fixed"};
  for (int l = 1; l < links; ++l) {
    const int parent = std::uniform_int_distribution<int>(0, l - 1)(rng);
    const char* type = types[std::uniform_int_distribution<int>(0, 3)(rng)];
    Eigen::Vector3d axis(u(rng), u(rng), u(rng));
    axis.normalize();
    if (l % 5 == 0) axis = -Eigen::Vector3d::Unit(l % 3);  // negative coordinate axes too
    x << "  <joint name=\"j" << l << "\" type=\"" << type << "\">\n    <parent link=\"l" << parent
      << "\"/>\n    <child link=\"l" << l << "\"/>\n    <origin xyz=\"" << u(rng) << " " << u(rng) << " "
      << u(rng) << "\" rpy=\"" << angle(rng) << " " << angle(rng) / 2 << " " << angle(rng) << "\"/>\n"
      << "    <axis xyz=\"" << axis.x() << " " << axis.y() << " " << axis.z() << "\"/>\n"
      << "    <limit lower=\"-2\" upper=\"2\" effort=\"1\" velocity=\"1\"/>\n  </joint>\n";
  }
  x << "</robot>\n";
  return x.str();
}

TEST(KdlTree, RandomTreesWithArbitraryAxesAndOrigins) {
  std::mt19937 rng(2013);
  for (int t = 0; t < 8; ++t) {
    const std::string xml = random_tree_urdf(rng, 16);
    Diagnostics diags;
    const auto m = load_urdf_string(xml, diags, {}, "random.urdf");
    ASSERT_TRUE(m.has_value());
    compare_every_frame_with_kdl(*m, xml, 100, 100 + static_cast<unsigned>(t));
  }
}

// The base placement moves every frame and rotates the Jacobian (KDL: base change of the chain).
TEST(Kinematics, BasePlacementMatchesKdlWithTheBaseFrame) {
  const KinematicModel m = load_shipped("iTaSC::pr2Robot");
  KDL::Tree tree;
  ASSERT_TRUE(kdl_parser::treeFromFile(*shipped_urdf_for_type("iTaSC::pr2Robot"), tree));
  KDL::Chain chain;
  ASSERT_TRUE(tree.getChain("base_footprint", "r_gripper_tool_frame", chain));
  const KDL::Frame base(KDL::Rotation::RPY(0.1, -0.2, 2.5), KDL::Vector(1.5, -0.3, 0.2));
  KDL::Chain placed;
  placed.addSegment(KDL::Segment("placement", KDL::Joint(KDL::Joint::None), base));
  placed.addChain(chain);
  KDL::ChainFkSolverPos_recursive fk(placed);
  KDL::ChainJntToJacSolver jac(placed);
  Data data(m);
  data.world_T_root = to_eigen(base);
  const int frame = *m.frame_index("r_gripper_tool_frame");
  const auto support = m.frame_support(frame);
  std::mt19937 rng(7);
  Matrix6X J(6, m.nq());
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::VectorXd q = random_q(m, rng);
    KDL::JntArray kq(placed.getNrOfJoints());
    for (std::size_t k = 0; k < support.size(); ++k) kq(static_cast<unsigned>(k)) = q[support[k]];
    KDL::Frame kf;
    KDL::Jacobian kj(placed.getNrOfJoints());
    fk.JntToCart(kq, kf);
    jac.JntToJac(kq, kj);
    EXPECT_TRUE(forward_kinematics(m, data, q).ok());
    EXPECT_TRUE(frame_jacobian(m, data, frame, J).ok());
    EXPECT_LT((frame_pose(data, frame).matrix() - to_eigen(kf).matrix()).cwiseAbs().maxCoeff(), 1e-12);
    for (std::size_t k = 0; k < support.size(); ++k)
      for (int r = 0; r < 6; ++r)
        EXPECT_NEAR(J(r, support[k]), kj(static_cast<unsigned>(r), static_cast<unsigned>(k)), 1e-12);
  }
}

TEST(Kinematics, JacobianMatchesFiniteDifferences) {
  for (const char* type : {"iTaSC::pr2Robot", "itasc::youBot", "itasc::panda"}) {
    const KinematicModel m = load_shipped(type);
    Data data(m);
    data.world_T_root.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    data.world_T_root.translation() = Eigen::Vector3d(0.3, -1.0, 0.5);
    std::mt19937 rng(99);
    Matrix6X J(6, m.nq());
    const double h = 1e-6;
    for (int trial = 0; trial < 50; ++trial) {
      const Eigen::VectorXd q = random_q(m, rng);
      for (int frame = 0; frame < m.num_frames(); ++frame) {
        EXPECT_TRUE(forward_kinematics(m, data, q).ok());
        EXPECT_TRUE(frame_jacobian(m, data, frame, J).ok());
        for (int i = 0; i < m.nq(); ++i) {
          Eigen::VectorXd qp = q, qm = q;
          qp[i] += h;
          qm[i] -= h;
          EXPECT_TRUE(forward_kinematics(m, data, qp).ok());
          const Eigen::Isometry3d Tp = frame_pose(data, frame);
          EXPECT_TRUE(forward_kinematics(m, data, qm).ok());
          const Eigen::Isometry3d Tm = frame_pose(data, frame);
          const Eigen::Vector3d v = (Tp.translation() - Tm.translation()) / (2 * h);
          const Eigen::AngleAxisd dR(Tp.linear() * Tm.linear().transpose());
          const Eigen::Vector3d w = dR.angle() * dR.axis() / (2 * h);
          ASSERT_LT((J.col(i).head<3>() - v).norm(), 1e-7) << type << " frame " << m.links()[frame].name << " q" << i;
          ASSERT_LT((J.col(i).tail<3>() - w).norm(), 1e-7) << type << " frame " << m.links()[frame].name << " q" << i;
        }
      }
    }
  }
}

// Both PR2 arms hang from the torso: its column is shared, the other arm's columns are zero.
TEST(Kinematics, Pr2ArmsShareTheTorso) {
  const KinematicModel m = load_shipped("iTaSC::pr2Robot");
  Data data(m);
  std::mt19937 rng(3);
  const Eigen::VectorXd q = random_q(m, rng);
  EXPECT_TRUE(forward_kinematics(m, data, q).ok());
  Matrix6X Jr(6, m.nq()), Jl(6, m.nq());
  EXPECT_TRUE(frame_jacobian(m, data, *m.frame_index("r_gripper_tool_frame"), Jr).ok());
  EXPECT_TRUE(frame_jacobian(m, data, *m.frame_index("l_gripper_tool_frame"), Jl).ok());
  const int torso = m.joints()[*m.joint_index("torso_lift_joint")].q_index;
  EXPECT_TRUE(Jr.col(torso).isApprox(Jl.col(torso)));
  EXPECT_TRUE(Jr.col(torso).head<3>().isApprox(Eigen::Vector3d::UnitZ()));
  for (int i = 0; i < m.nq(); ++i) {
    const std::string& n = m.q_joint(i).name;
    if (n.rfind("l_", 0) == 0 || n.rfind("head", 0) == 0) {
      EXPECT_TRUE(Jr.col(i).isZero()) << n;
    }
    if (n.rfind("r_", 0) == 0 || n.rfind("head", 0) == 0) {
      EXPECT_TRUE(Jl.col(i).isZero()) << n;
    }
  }
}

TEST(Kinematics, ChangeReferencePointMatchesKdl) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  KDL::Jacobian kj(4);
  Matrix6X J(6, 4);
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 6; ++r) J(r, c) = kj(static_cast<unsigned>(r), static_cast<unsigned>(c)) = u(rng);
  const Eigen::Vector3d from(0.2, 0.1, -0.4), to(-0.5, 0.9, 0.3);
  kj.changeRefPoint(KDL::Vector(to.x() - from.x(), to.y() - from.y(), to.z() - from.z()));
  change_reference_point(J, from, to);
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 6; ++r) EXPECT_NEAR(J(r, c), kj(static_cast<unsigned>(r), static_cast<unsigned>(c)), 1e-15);
}

TEST(Kinematics, EvaluationAllocatesNothing) {
  const KinematicModel m = load_shipped("iTaSC::pr2Robot");
  Data data(m);
  Matrix6X J(6, m.nq());
  Eigen::Isometry3d pose;
  std::mt19937 rng(1);
  const Eigen::VectorXd q = random_q(m, rng);
  const int r = *m.frame_index("r_gripper_tool_frame");
  const int l = *m.frame_index("l_gripper_tool_frame");
  Eigen::Matrix<double, 6, Eigen::Dynamic> big(6, 40);  // a robot's block in a stacked Jacobian
  bool ok = true;
  testing::AllocationCounter counter;
  for (int k = 0; k < 10; ++k) {
    ok &= forward_kinematics(m, data, q).ok();
    ok &= frame_jacobian(m, data, r, J).ok();
    ok &= frame_jacobian(m, data, l, big.middleCols(3, m.nq())).ok();
    ok &= frame_pose_jacobian(m, data, q, r, pose, J).ok();
    change_reference_point(J, pose.translation(), frame_pose(data, l).translation());
  }
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_TRUE(ok);
}

TEST(Kinematics, SizeAndValueErrorsAreReportedNotAsserted) {
  const KinematicModel m = load_shipped("iTaSC::pr2Robot");
  Data data(m);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(7);
  Result r = forward_kinematics(m, data, q);
  EXPECT_EQ(r.status, Status::WrongSize);
  EXPECT_EQ(describe(r), "wrong size: expected 17, got 7");
  q = Eigen::VectorXd::Zero(17);
  q[4] = std::nan("");
  r = forward_kinematics(m, data, q);
  EXPECT_EQ(r.status, Status::NotFinite);
  EXPECT_EQ(describe(r), "q[4] is not finite");
  Matrix6X J(6, 3);
  q[4] = 0;
  EXPECT_TRUE(forward_kinematics(m, data, q).ok());
  EXPECT_EQ(describe(frame_jacobian(m, data, 0, J)), "wrong size: expected 17, got 3");
  J.resize(6, 17);
  EXPECT_EQ(describe(frame_jacobian(m, data, 99, J)),
            "frame index 99 out of range (the model has " + std::to_string(m.num_frames()) + " frames)");
}

// The drawer example's scene (docs/design.md, The running example): with the PR2 at the origin and the cupboard
// 0.8 m in front of it, the handle is within the right arm's reach closed and fully open, and the
// PR2's initial configuration holds the gripper in front of the body.
TEST(ShippedRobots, DrawerExampleIsReachable) {
  const KinematicModel pr2 = load_shipped("iTaSC::pr2Robot");
  const KinematicModel cupboard = load_shipped("itasc::Cupboard");
  Data d(pr2), dc(cupboard);
  const Eigen::VectorXd q0 = pr2.initial_configuration();
  for (int i = 0; i < pr2.nq(); ++i) {
    EXPECT_GT(q0[i], pr2.lower_limits()[i]) << pr2.q_joint(i).name;
    EXPECT_LT(q0[i], pr2.upper_limits()[i]) << pr2.q_joint(i).name;
  }
  EXPECT_TRUE(forward_kinematics(pr2, d, q0).ok());
  const Eigen::Vector3d tool = frame_pose(d, *pr2.frame_index("r_gripper_tool_frame")).translation();
  EXPECT_GT(tool.x(), 0.4);
  EXPECT_GT(tool.z(), 0.5);
  EXPECT_LT(tool.z(), 1.0);
  const Eigen::Vector3d shoulder = frame_pose(d, *pr2.frame_index("r_shoulder_lift_link")).translation();
  dc.world_T_root.translation() = Eigen::Vector3d(0.8, 0, 0);
  for (double open : {0.0, 0.45}) {
    Eigen::VectorXd qc = Eigen::VectorXd::Zero(cupboard.nq());  // the door shut
    qc[0] = open;
    EXPECT_TRUE(forward_kinematics(cupboard, dc, qc).ok());
    const Eigen::Vector3d handle = frame_pose(dc, *cupboard.frame_index("handle")).translation();
    EXPECT_LT((handle - shoulder).norm(), 0.4 + 0.321 + 0.18 - 0.05) << "opening " << open;
  }
}

TEST(ShippedUrdfs, EveryRegisteredTypeShipsItsFileAndAModelMayOverrideIt) {
  const auto pr2 = shipped_urdf_for_type("iTaSC::pr2Robot");
  ASSERT_TRUE(pr2.has_value());
  EXPECT_EQ(*pr2, data_dir() + "/robots/pr2.urdf");
  EXPECT_TRUE(std::filesystem::exists(*pr2));
  EXPECT_EQ(shipped_models().size(), 6u);  // pr2, youBot, panda, cupboard, fixed object, tray
  for (const runtime::ComponentType* s : shipped_models())
    EXPECT_TRUE(std::filesystem::exists(data_dir() + "/" + s->urdf)) << s->urdf;
  EXPECT_EQ(shipped_urdf_for_type("pr2"), pr2);
  EXPECT_FALSE(shipped_urdf_for_type("iTaSC::pr3Robot").has_value());
  EXPECT_EQ(urdf_for_entity("robots/pr2.urdf", "file://my/robot.urdf", "/models"),
            std::optional<std::string>("/models/my/robot.urdf"));
  EXPECT_EQ(urdf_for_entity("robots/pr2.urdf", std::nullopt, "/models"), pr2);
  EXPECT_EQ(urdf_for_entity("", std::nullopt, "/models"), std::nullopt);
  Diagnostics diags;
  const KinematicModel* fixed = cached_model(*shipped_urdf_for_type("iTaSC::FixedObject"), diags, false);
  ASSERT_NE(fixed, nullptr);
  EXPECT_EQ(fixed->frame_names(), std::vector<std::string>{"handle"});
  const KinematicModel* pr2_model = cached_model(*pr2, diags);
  ASSERT_NE(pr2_model, nullptr);
  const auto pr2_frames = pr2_model->frame_names();
  EXPECT_NE(std::find(pr2_frames.begin(), pr2_frames.end(), "r_gripper_tool_frame"), pr2_frames.end());
  EXPECT_TRUE(diags.empty());
}

// ---- bad URDFs: each gives one exact diagnostic, never a crash, and urdfdom stays quiet ----

std::string load_error(const std::string& xml) {
  Diagnostics diags;
  ::testing::internal::CaptureStderr();
  const auto m = load_urdf_string(xml, diags, {}, "bad.urdf");
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_FALSE(m.has_value());
  EXPECT_EQ(err, "");
  std::string out;
  for (const Diagnostic& d : diags.items()) {
    out += format_line(d);
    if (!d.help.empty()) out += " [help: " + d.help + "]";
    out += "\n";
  }
  return out;
}

const char* kHead = "<?xml version=\"1.0\"?>\n<robot name=\"r\">\n  <link name=\"a\"/>\n  <link name=\"b\"/>\n";

std::string joint(const std::string& body, const std::string& type = "revolute",
                  const std::string& name = "j1") {
  return "  <joint name=\"" + name + "\" type=\"" + type + "\">\n" + body + "  </joint>\n";
}
const char* kParentChild = "    <parent link=\"a\"/>\n    <child link=\"b\"/>\n";
const char* kLimit = "    <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>\n";

TEST(BadUrdf, MissingParentLink) {
  EXPECT_EQ(load_error(std::string(kHead) +
                       joint("    <parent link=\"c\"/>\n    <child link=\"b\"/>\n" + std::string(kLimit)) +
                       "</robot>\n"),
            "bad.urdf:6: err@ joint[j1].parent: parent link 'c' of joint 'j1' does not exist "
            "[help: did you mean 'a'?]\n");
}

TEST(BadUrdf, JointWithoutParent) {
  EXPECT_EQ(load_error(std::string(kHead) + joint("    <child link=\"b\"/>\n" + std::string(kLimit)) +
                       "</robot>\n"),
            "bad.urdf:5: err@ joint[j1]: joint has no <parent link=\"...\"/>\n");
}

TEST(BadUrdf, Cycle) {
  EXPECT_EQ(load_error(std::string(kHead) + "  <link name=\"c\"/>\n" +
                       joint(std::string(kParentChild), "fixed", "j1") +
                       joint("    <parent link=\"b\"/>\n    <child link=\"a\"/>\n", "fixed", "j2") +
                       "</robot>\n"),
            "bad.urdf:6: err@ joint[j1]: joints form a cycle: 'j1' (a -> b), 'j2' (b -> a); a URDF "
            "is a tree\n");
}

TEST(BadUrdf, TwoParents) {
  EXPECT_EQ(load_error(std::string(kHead) + "  <link name=\"c\"/>\n" +
                       joint(std::string(kParentChild), "fixed", "j1") +
                       joint("    <parent link=\"c\"/>\n    <child link=\"b\"/>\n", "fixed", "j2") +
                       "</robot>\n"),
            "bad.urdf:10: err@ joint[j2]: link 'b' has two parent joints, 'j1' (line 6) and 'j2': "
            "a URDF is a tree\n");
}

TEST(BadUrdf, UnknownJointType) {
  EXPECT_EQ(load_error(std::string(kHead) + joint(std::string(kParentChild) + kLimit, "revolut") +
                       "</robot>\n"),
            "bad.urdf:5: err@ joint[j1]: unknown joint type 'revolut' (valid: revolute, continuous, "
            "prismatic, fixed) [help: did you mean 'revolute'?]\n");
}

TEST(BadUrdf, FloatingJointIsNotSupported) {
  EXPECT_EQ(load_error(std::string(kHead) + joint(std::string(kParentChild), "floating") + "</robot>\n"),
            "bad.urdf:5: err@ joint[j1]: joint type 'floating' is not supported: itasc models trees "
            "of 1-DOF joints (revolute, continuous, prismatic, fixed) [help: model a mobile base as "
            "prismatic x, prismatic y and a continuous yaw joint]\n");
}

TEST(BadUrdf, NanInOrigin) {
  EXPECT_EQ(load_error(std::string(kHead) +
                       joint(std::string(kParentChild) + "    <origin xyz=\"0 nan 0.1\" rpy=\"0 0 0\"/>\n" + kLimit) +
                       "</robot>\n"),
            "bad.urdf:8: err@ joint[j1].origin: xyz is not finite: '0 nan 0.1'\n");
  EXPECT_EQ(load_error(std::string(kHead) +
                       joint(std::string(kParentChild) + "    <origin xyz=\"0 0 0\" rpy=\"0 0\"/>\n" + kLimit) +
                       "</robot>\n"),
            "bad.urdf:8: err@ joint[j1].origin: rpy is not three numbers: '0 0'\n");
}

TEST(BadUrdf, LimitsOutOfOrderAndMissing) {
  EXPECT_EQ(load_error(std::string(kHead) +
                       joint(std::string(kParentChild) +
                             "    <limit lower=\"1\" upper=\"-1\" effort=\"1\" velocity=\"1\"/>\n") +
                       "</robot>\n"),
            "bad.urdf:8: err@ joint[j1].limit: lower limit 1 is above upper limit -1\n");
  EXPECT_EQ(load_error(std::string(kHead) + joint(std::string(kParentChild), "prismatic") + "</robot>\n"),
            "bad.urdf:5: err@ joint[j1]: a prismatic joint needs <limit lower=\"...\" upper=\"...\" "
            "effort=\"...\" velocity=\"...\"/>\n");
}

TEST(BadUrdf, LimitWithoutVelocityOrEffort) {
  EXPECT_EQ(load_error(std::string(kHead) +
                       joint(std::string(kParentChild) + "    <limit lower=\"0\" upper=\"1\" effort=\"1\"/>\n") +
                       "</robot>\n"),
            "bad.urdf:8: err@ joint[j1].limit: <limit> has no velocity attribute (a URDF limit needs "
            "effort and velocity)\n");
  EXPECT_EQ(load_error(std::string(kHead) +
                       joint(std::string(kParentChild) + "    <origin xyz=\"1e400 0 0\"/>\n" + kLimit) +
                       "</robot>\n"),
            "bad.urdf:8: err@ joint[j1].origin: xyz is not finite: '1e400 0 0'\n");
}

TEST(BadUrdf, RevoluteWithoutRangeIsAWarning) {
  Diagnostics diags;
  const auto m = load_urdf_string(std::string(kHead) +
                                      joint(std::string(kParentChild) +
                                            "    <limit effort=\"1\" velocity=\"1\"/>\n") +
                                      "</robot>\n",
                                  diags, {}, "locked.urdf");
  ASSERT_TRUE(m.has_value());
  ASSERT_EQ(diags.size(), 1u);
  EXPECT_EQ(format_line(diags.items()[0]),
            "locked.urdf:8: warn@ joint[j1].limit: limits [0, 0]: joint 'j1' cannot move (lower and "
            "upper default to 0)");
}

TEST(BadUrdf, ZeroAxis) {
  EXPECT_EQ(load_error(std::string(kHead) +
                       joint(std::string(kParentChild) + "    <axis xyz=\"0 0 0\"/>\n" + kLimit) + "</robot>\n"),
            "bad.urdf:8: err@ joint[j1].axis: axis is zero: '0 0 0'\n");
}

TEST(BadUrdf, DuplicateLinkAndTwoRoots) {
  EXPECT_EQ(load_error(std::string(kHead) + "  <link name=\"a\"/>\n</robot>\n"),
            "bad.urdf:5: err@ link[a]: duplicate link name 'a' (first defined at line 3)\n");
  EXPECT_EQ(load_error(std::string(kHead) + "</robot>\n"),
            "bad.urdf:2: err@ robot: 2 root links ('a', 'b'): a model is one tree [help: connect "
            "them with a fixed joint]\n");
}

TEST(BadUrdf, MalformedXmlAndWrongRoot) {
  EXPECT_EQ(load_error("<robot name=\"r\">\n  <link name=\"a\">\n</robot>\n"),
            "bad.urdf:2: err@ : not well-formed XML: mismatched element\n");
  EXPECT_EQ(load_error("<?xml version=\"1.0\"?>\n<sdf version=\"1.6\"/>\n"),
            "bad.urdf:2: err@ : not a URDF: the root element is <sdf>, expected <robot>\n");
}

TEST(BadUrdf, InitialConfigurationNamesAJointTheModelLacks) {
  EXPECT_EQ(load_error(std::string(kHead) + joint(std::string(kParentChild) + kLimit) +
                       "  <initial_configuration>\n    <position joint=\"j2\" value=\"0.5\"/>\n"
                       "    <position joint=\"j1\" value=\"1.5\"/>\n  </initial_configuration>\n</robot>\n"),
            "bad.urdf:11: err@ initial_configuration: unknown joint 'j2' [help: did you mean 'j1'?]\n"
            "bad.urdf:12: err@ initial_configuration: value 1.5 of joint 'j1' is outside its limits "
            "[-1.000000, 1.000000]\n");
}

TEST(BadUrdf, UnreadableFile) {
  Diagnostics diags;
  EXPECT_FALSE(load_urdf_file("tests/kinematics/no_such.urdf", diags).has_value());
  ASSERT_EQ(diags.size(), 1u);
  EXPECT_EQ(format_line(diags.items()[0]),
            "tests/kinematics/no_such.urdf: err@ : cannot read URDF file 'tests/kinematics/no_such.urdf'");
}

TEST(BadUrdf, MimicIsAWarningNotAnError) {
  Diagnostics diags;
  const auto m = load_urdf_string(std::string(kHead) + "  <link name=\"c\"/>\n" +
                                      joint(std::string(kParentChild) + kLimit) +
                                      joint("    <parent link=\"b\"/>\n    <child link=\"c\"/>\n" +
                                                std::string(kLimit) + "    <mimic joint=\"j1\"/>\n",
                                            "revolute", "j2") +
                                      "</robot>\n",
                                  diags, {}, "mimic.urdf");
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->nq(), 2);
  ASSERT_EQ(diags.size(), 1u);
  EXPECT_EQ(format_line(diags.items()[0]),
            "mimic.urdf:15: warn@ joint[j2].mimic: mimic is ignored: itasc moves joint 'j2' independently");
}

}  // namespace
}  // namespace itasc::kinematics
