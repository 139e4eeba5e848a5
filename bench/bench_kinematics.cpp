// Kinematics against Orocos KDL, the library the original iTaSC used, and DART, in the same run.
//   PR2/FramePoseJacobian: pose + world Jacobian of r_gripper_tool_frame (torso + right arm);
//   baselines: KDL (ChainFkSolverPos_recursive + ChainJntToJacSolver on the chain to the frame)
//   and DART 6.12 (the skeleton DART's own URDF loader builds from the same file, fixed root:
//   setPositions, then the BodyNode's getWorldTransform and getWorldJacobian). Before timing,
//   both are compared with ours at every configuration: pose and Jacobian to 1e-12.
//   VKC/CylindricalIkJacobian: the paper's cylindrical chain, chi_f from T_o1_o2 (previous chi_f
//   as the start) and J_f; KDL: ChainIkSolverPos_LMA + ChainJntToJacSolver on the same chain.
#include <benchmark/benchmark.h>

#include <dart/dynamics/BodyNode.hpp>
#include <dart/dynamics/DegreeOfFreedom.hpp>
#include <dart/dynamics/Skeleton.hpp>
#include <dart/utils/urdf/DartLoader.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>
#include <random>

#include "itasc/core/diagnostic.hpp"
#include "itasc/core/source.hpp"
#include "itasc/kinematics/model.hpp"
#include "itasc/kinematics/vkc.hpp"
#include "ratio.hpp"

namespace {

namespace kin = itasc::kinematics;

ITASC_BENCH_TARGET("PR2/FramePoseJacobian", 5.0);
ITASC_BENCH_TARGET("VKC/CylindricalIkJacobian", 5.0);

constexpr int kConfigs = 64;

struct Pr2 {
  kin::Model model;
  int frame = 0;
  std::vector<Eigen::VectorXd> q;    // full model q
  std::vector<KDL::JntArray> kdl_q;  // the chain's joints
  KDL::Chain chain;

  static const Pr2& get() {
    static const Pr2 p = make();
    return p;
  }
  static Pr2 make() {
    itasc::Diagnostics diags;
    const std::string path = itasc::data_dir() + "/robots/pr2.urdf";
    Pr2 p{*kin::load_urdf_file(path, diags), 0, {}, {}, {}};
    p.frame = *p.model.frame_index("r_gripper_tool_frame");
    KDL::Tree tree;
    kdl_parser::treeFromFile(path, tree);
    tree.getChain("base_link", "r_gripper_tool_frame", p.chain);
    std::mt19937 rng(42);
    const auto support = p.model.frame_support(p.frame);
    for (int k = 0; k < kConfigs; ++k) {
      Eigen::VectorXd q(p.model.nq());
      for (int i = 0; i < p.model.nq(); ++i) {
        const double lo =
            std::isfinite(p.model.lower_limits()[i]) ? p.model.lower_limits()[i] : -M_PI;
        const double hi =
            std::isfinite(p.model.upper_limits()[i]) ? p.model.upper_limits()[i] : M_PI;
        q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
      }
      KDL::JntArray kq(static_cast<unsigned>(support.size()));
      for (std::size_t s = 0; s < support.size(); ++s) kq(static_cast<unsigned>(s)) = q[support[s]];
      p.q.push_back(q);
      p.kdl_q.push_back(kq);
    }
    return p;
  }
};

void Pr2FramePoseJacobianItasc(benchmark::State& state) {
  const Pr2& p = Pr2::get();
  kin::Data data(p.model);
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, p.model.nq());
  Eigen::Isometry3d pose;
  std::size_t k = 0;
  for (auto _ : state) {
    kin::frame_pose_jacobian(p.model, data, p.q[k++ % kConfigs], p.frame, pose, J);
    benchmark::DoNotOptimize(pose.data());
    benchmark::DoNotOptimize(J.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(Pr2FramePoseJacobianItasc)->Name("PR2/FramePoseJacobian/itasc");

void Pr2FramePoseJacobianBaseline(benchmark::State& state) {
  const Pr2& p = Pr2::get();
  KDL::ChainFkSolverPos_recursive fk(p.chain);
  KDL::ChainJntToJacSolver jac(p.chain);
  KDL::Frame pose;
  KDL::Jacobian J(p.chain.getNrOfJoints());
  std::size_t k = 0;
  for (auto _ : state) {
    const KDL::JntArray& q = p.kdl_q[k++ % kConfigs];
    fk.JntToCart(q, pose);
    jac.JntToJac(q, J);
    benchmark::DoNotOptimize(&pose);
    benchmark::DoNotOptimize(J.data.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(Pr2FramePoseJacobianBaseline)->Name("PR2/FramePoseJacobian/baseline");

// DART: the PR2 skeleton and, per configuration, its positions in DART's DOF order.
struct Pr2Dart {
  dart::dynamics::SkeletonPtr skel;
  dart::dynamics::BodyNode* body = nullptr;
  std::vector<Eigen::VectorXd> q;  // DART's generalized coordinates
  std::vector<int> column_of_dof;  // our q index of each DART DOF
  std::string mismatch;            // empty: pose and Jacobian agree with ours to 1e-12

  static const Pr2Dart& get() {
    static const Pr2Dart d = make();
    return d;
  }
  static Pr2Dart make() {
    const Pr2& p = Pr2::get();
    Pr2Dart d;
    dart::utils::DartLoader::Options opt;
    opt.mDefaultRootJointType = dart::utils::DartLoader::RootJointType::FIXED;
    dart::utils::DartLoader loader(opt);
    d.skel = loader.parseSkeleton(
        dart::common::Uri::createFromPath(itasc::data_dir() + "/robots/pr2.urdf"));
    if (!d.skel) {
      d.mismatch = "DART could not load robots/pr2.urdf";
      return d;
    }
    d.body = d.skel->getBodyNode("r_gripper_tool_frame");
    const auto names = p.model.q_names();
    for (std::size_t i = 0; i < d.skel->getNumDofs(); ++i) {
      // DART names a 1-DOF joint's DOF after the joint.
      const std::string n = d.skel->getDof(i)->getName();
      const auto it = std::find(names.begin(), names.end(), n);
      if (it == names.end()) {
        d.mismatch = "DART DOF " + n + " is not a joint of our model";
        return d;
      }
      d.column_of_dof.push_back(static_cast<int>(it - names.begin()));
    }
    if (!d.body || d.column_of_dof.size() != static_cast<std::size_t>(p.model.nq())) {
      d.mismatch = "DART's skeleton has other frames or joints than ours";
      return d;
    }
    kin::Data data(p.model);
    Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, p.model.nq());
    Eigen::Isometry3d pose;
    double worst = 0.0;
    for (int k = 0; k < kConfigs; ++k) {
      Eigen::VectorXd qd(d.skel->getNumDofs());
      for (int i = 0; i < qd.size(); ++i)
        qd[i] = p.q[static_cast<std::size_t>(k)][d.column_of_dof[static_cast<std::size_t>(i)]];
      d.q.push_back(qd);
      kin::frame_pose_jacobian(p.model, data, p.q[static_cast<std::size_t>(k)], p.frame, pose, J);
      d.skel->setPositions(qd);
      const Eigen::Isometry3d& T = d.body->getWorldTransform();
      worst = std::max(worst, (T.matrix() - pose.matrix()).cwiseAbs().maxCoeff());
      // DART: 6 x (the body's dependent DOFs), angular rows first; ours: linear first, all q.
      const dart::math::Jacobian& Jd = d.body->getWorldJacobian();
      Eigen::Matrix<double, 6, Eigen::Dynamic> Jmapped =
          Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, p.model.nq());
      for (std::size_t c = 0; c < d.body->getNumDependentGenCoords(); ++c) {
        const int col = d.column_of_dof[d.body->getDependentGenCoordIndex(c)];
        Jmapped.col(col).head<3>() = Jd.col(static_cast<int>(c)).tail<3>();
        Jmapped.col(col).tail<3>() = Jd.col(static_cast<int>(c)).head<3>();
      }
      worst = std::max(worst, (Jmapped - J).cwiseAbs().maxCoeff());
    }
    if (worst > 1e-12)
      d.mismatch = "DART's pose or Jacobian differs from ours by " + std::to_string(worst);
    return d;
  }
};

void Pr2FramePoseJacobianDart(benchmark::State& state) {
  const Pr2Dart& d = Pr2Dart::get();
  if (!d.mismatch.empty()) {
    state.SkipWithError(d.mismatch.c_str());
    return;
  }
  std::size_t k = 0;
  for (auto _ : state) {
    d.skel->setPositions(d.q[k++ % kConfigs]);
    const Eigen::Isometry3d& T = d.body->getWorldTransform();
    const dart::math::Jacobian& J = d.body->getWorldJacobian();
    benchmark::DoNotOptimize(T.data());
    benchmark::DoNotOptimize(J.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(Pr2FramePoseJacobianDart)->Name("PR2/FramePoseJacobian/baseline_dart");

// A slowly moving handle: consecutive poses along a smooth path, each solved from the previous
// solution, as in the control loop.
struct CylPath {
  std::vector<Eigen::Isometry3d> T;
  std::vector<KDL::Frame> kdl_T;
  Eigen::VectorXd start;
  static const CylPath& get() {
    static const CylPath c = make();
    return c;
  }
  static CylPath make() {
    CylPath c;
    const auto v = kin::Vkc::create(std::vector<kin::Primitive>{
        kin::Primitive::TransZ, kin::Primitive::RotZ, kin::Primitive::TransX, kin::Primitive::RotX,
        kin::Primitive::RotY, kin::Primitive::RotZ});
    for (int k = 0; k < 1000; ++k) {
      const double t = k * 1e-3;
      Eigen::VectorXd chi(6);
      chi << 0.1 + 0.05 * std::sin(t), 0.3 + t, 0.5 + 0.1 * std::cos(2 * t), 0.2 * std::sin(3 * t),
          0.3 - t * 0.2, 0.1 + t;
      if (k == 0) c.start = chi;
      Eigen::Isometry3d T;
      v->forward(chi, T);
      c.T.push_back(T);
      KDL::Frame f;
      for (int r = 0; r < 3; ++r) {
        for (int cc = 0; cc < 3; ++cc) f.M(r, cc) = T.linear()(r, cc);
        f.p[r] = T.translation()[r];
      }
      c.kdl_T.push_back(f);
    }
    return c;
  }
};

void VkcCylindricalItasc(benchmark::State& state) {
  const CylPath& c = CylPath::get();
  const auto v = kin::Vkc::create(std::vector<kin::Primitive>{
      kin::Primitive::TransZ, kin::Primitive::RotZ, kin::Primitive::TransX, kin::Primitive::RotX,
      kin::Primitive::RotY, kin::Primitive::RotZ});
  Eigen::VectorXd chi = c.start;
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, 6);
  std::size_t k = 0;
  for (auto _ : state) {
    if (k % c.T.size() == 0) chi = c.start;
    v->inverse(c.T[k++ % c.T.size()], chi);
    v->jacobian(chi, J);
    benchmark::DoNotOptimize(chi.data());
    benchmark::DoNotOptimize(J.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(VkcCylindricalItasc)->Name("VKC/CylindricalIkJacobian/itasc");

void VkcCylindricalBaseline(benchmark::State& state) {
  const CylPath& c = CylPath::get();
  KDL::Chain chain;
  for (KDL::Joint::JointType t : {KDL::Joint::TransZ, KDL::Joint::RotZ, KDL::Joint::TransX,
                                  KDL::Joint::RotX, KDL::Joint::RotY, KDL::Joint::RotZ})
    chain.addSegment(KDL::Segment(KDL::Joint(t)));
  KDL::ChainIkSolverPos_LMA ik(chain, 1e-10, 500, 1e-15);
  KDL::ChainJntToJacSolver jac(chain);
  KDL::JntArray chi(6), out(6);
  for (int i = 0; i < 6; ++i) chi(static_cast<unsigned>(i)) = c.start[i];
  KDL::Jacobian J(6);
  std::size_t k = 0;
  for (auto _ : state) {
    if (k % c.T.size() == 0)
      for (int i = 0; i < 6; ++i) chi(static_cast<unsigned>(i)) = c.start[i];
    ik.CartToJnt(chi, c.kdl_T[k++ % c.T.size()], out);
    chi = out;
    jac.JntToJac(chi, J);
    benchmark::DoNotOptimize(chi.data.data());
    benchmark::DoNotOptimize(J.data.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(VkcCylindricalBaseline)->Name("VKC/CylindricalIkJacobian/baseline");

}  // namespace
