// Virtual kinematic chains: forward kinematics against direct composition, J_f against finite
// differences, inverse kinematics round trips and continuity, the rank check's messages.
#include <gtest/gtest.h>

#include <random>

#include "alloc_counter.hpp"
#include "itasc/kinematics/vkc.hpp"

namespace itasc::kinematics {
namespace {

using Matrix6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using P = Primitive;

const std::vector<P> kCylindrical = {P::TransZ, P::RotZ, P::TransX, P::RotX, P::RotY, P::RotZ};

Vkc make(const std::vector<P>& chain) {
  auto v = Vkc::create(chain);
  EXPECT_TRUE(v.has_value());
  return *v;
}

// Direct composition with Eigen's own transforms, independent of the implementation.
Eigen::Isometry3d compose(const std::vector<P>& chain, const Eigen::VectorXd& chi) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (std::size_t i = 0; i < chain.size(); ++i) {
    const int a = static_cast<int>(chain[i]) % 3;
    const Eigen::Vector3d axis = Eigen::Vector3d::Unit(a);
    if (static_cast<int>(chain[i]) >= 3) {
      T = T * Eigen::AngleAxisd(chi[static_cast<Eigen::Index>(i)], axis);
    } else {
      T = T * Eigen::Translation3d(axis * chi[static_cast<Eigen::Index>(i)]);
    }
  }
  return T;
}

Eigen::VectorXd random_chi(const std::vector<P>& chain, std::mt19937& rng) {
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), length(-1.0, 1.0);
  Eigen::VectorXd chi(static_cast<Eigen::Index>(chain.size()));
  for (std::size_t i = 0; i < chain.size(); ++i)
    chi[static_cast<Eigen::Index>(i)] = static_cast<int>(chain[i]) >= 3 ? angle(rng) : length(rng);
  return chi;
}

double pose_error(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff();
}

const std::vector<std::vector<P>> kChains = {
    kCylindrical,
    {P::TransX, P::TransY, P::TransZ, P::RotX, P::RotY, P::RotZ},
    {P::RotZ, P::TransX, P::RotY, P::TransZ, P::RotX, P::TransY},
    {P::TransY, P::RotZ, P::RotX, P::TransZ},
    {P::RotX, P::RotY, P::TransX, P::TransZ, P::RotZ, P::RotX, P::TransY, P::RotY},
};

TEST(Vkc, ForwardMatchesDirectComposition) {
  std::mt19937 rng(11);
  for (const auto& chain : kChains) {
    const Vkc v = make(chain);
    for (int k = 0; k < 200; ++k) {
      const Eigen::VectorXd chi = random_chi(chain, rng);
      Eigen::Isometry3d T;
      ASSERT_EQ(v.forward(chi, T), VkcStatus::Ok);
      EXPECT_LT(pose_error(T, compose(chain, chi)), 1e-14);
    }
  }
}

// Column i: velocity of o2's origin and angular velocity, in o1 coordinates, for chidot_i = 1.
TEST(Vkc, JacobianMatchesFiniteDifferences) {
  std::mt19937 rng(12);
  const double h = 1e-6;
  for (const auto& chain : kChains) {
    const Vkc v = make(chain);
    Matrix6X J(6, v.dof());
    for (int k = 0; k < 100; ++k) {
      const Eigen::VectorXd chi = random_chi(chain, rng);
      ASSERT_EQ(v.jacobian(chi, J), VkcStatus::Ok);
      for (int i = 0; i < v.dof(); ++i) {
        Eigen::VectorXd cp = chi, cm = chi;
        cp[i] += h;
        cm[i] -= h;
        const Eigen::Isometry3d Tp = compose(chain, cp), Tm = compose(chain, cm);
        const Eigen::Vector3d vel = (Tp.translation() - Tm.translation()) / (2 * h);
        const Eigen::AngleAxisd dR(Tp.linear() * Tm.linear().transpose());
        const Eigen::Vector3d w = dR.angle() * dR.axis() / (2 * h);
        EXPECT_LT((J.col(i).head<3>() - vel).norm(), 1e-8);
        EXPECT_LT((J.col(i).tail<3>() - w).norm(), 1e-8);
      }
    }
  }
}

TEST(Vkc, ClosedFormIsUsedForThePapersCylindricalChain) {
  EXPECT_TRUE(make(kCylindrical).closed_form());
  EXPECT_TRUE(make({P::TransX, P::TransY, P::TransZ, P::RotX, P::RotY, P::RotZ}).closed_form());
  EXPECT_TRUE(make({P::TransY, P::TransX, P::TransZ, P::RotZ, P::RotY, P::RotZ}).closed_form());
  EXPECT_FALSE(make({P::RotZ, P::TransX, P::RotY, P::TransZ, P::RotX, P::TransY}).closed_form());
}

// chi -> T -> chi, away from singularities (r not 0, the Euler angles' middle one not at +-pi/2),
// with the previous value as hint a little off.
TEST(Vkc, CylindricalRoundTrip) {
  const Vkc v = make(kCylindrical);
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), mid(-1.4, 1.4), r(0.1, 1.5),
      z(-1, 1), noise(-0.2, 0.2);
  int checked = 0;
  for (int k = 0; k < 5000; ++k) {
    Eigen::VectorXd chi(6);
    chi << z(rng), angle(rng), r(rng), angle(rng), mid(rng), angle(rng);
    Eigen::Isometry3d T;
    (void)v.forward(chi, T);
    Eigen::VectorXd sol = chi;
    for (int i = 0; i < 6; ++i) sol[i] += noise(rng);
    const VkcIkResult res = v.inverse(T, sol);
    ASSERT_TRUE(res.ok()) << vkc_status_name(res.status);
    EXPECT_EQ(res.iterations, 0);
    ASSERT_LT((sol - chi).cwiseAbs().maxCoeff(), 1e-9) << "chi " << chi.transpose() << "\nsol " << sol.transpose();
    ++checked;
  }
  EXPECT_EQ(checked, 5000);
}

// Whatever the hint, the solution reproduces the pose (possibly another branch).
TEST(Vkc, InverseReproducesThePoseFromAnyHint) {
  std::mt19937 rng(14);
  for (const auto& chain : kChains) {
    if (chain.size() != 6) continue;
    const Vkc v = make(chain);
    for (int k = 0; k < 300; ++k) {
      const Eigen::VectorXd chi = random_chi(chain, rng);
      Eigen::Isometry3d T, back;
      (void)v.forward(chi, T);
      Eigen::VectorXd sol = v.closed_form() ? Eigen::VectorXd(random_chi(chain, rng))
                                            : Eigen::VectorXd(chi + 0.3 * Eigen::VectorXd::Random(6));
      const VkcIkResult res = v.inverse(T, sol);
      ASSERT_TRUE(res.ok()) << vkc_status_name(res.status) << " " << res.position_error;
      (void)v.forward(sol, back);
      EXPECT_LT(pose_error(back, T), 1e-9);
    }
  }
}

// The damped Newton iteration from a nearby hint finds that solution for chains without a
// closed form (and agrees with the closed form where there is one).
TEST(Vkc, NewtonRoundTrip) {
  std::mt19937 rng(15);
  std::uniform_real_distribution<double> noise(-0.05, 0.05);
  for (const auto& chain : kChains) {
    const Vkc v = make(chain);
    for (int k = 0; k < 500; ++k) {
      const Eigen::VectorXd chi = random_chi(chain, rng);
      Eigen::Isometry3d T;
      (void)v.forward(chi, T);
      Eigen::VectorXd sol = chi;
      for (int i = 0; i < v.dof(); ++i) sol[i] += noise(rng);
      const VkcIkResult res = v.inverse_newton(T, sol);
      if (chain.size() < 6) {
        // a 4-DOF chain reaches its own poses exactly; the iterate must land on one
        ASSERT_TRUE(res.ok()) << vkc_status_name(res.status);
        Eigen::Isometry3d back;
        (void)v.forward(sol, back);
        EXPECT_LT(pose_error(back, T), 1e-9);
        continue;
      }
      ASSERT_TRUE(res.ok()) << vkc_status_name(res.status) << " after " << res.iterations;
      if (chain.size() == 6) {
        // Non-redundant chain: locally unique, so the nearby solution is chi itself.
        Matrix6X J(6, 6);
        (void)v.jacobian(chi, J);
        if (Eigen::JacobiSVD<Matrix6X>(J).singularValues()[5] < 0.05) continue;
        EXPECT_LT((sol - chi).cwiseAbs().maxCoeff(), 1e-8);
      } else {
        Eigen::Isometry3d back;
        (void)v.forward(sol, back);
        EXPECT_LT(pose_error(back, T), 1e-9);
      }
    }
  }
}

// A smooth relative motion that winds the angle around the handle twice and flips the Euler
// angles through +-pi: feeding back the previous chi gives the continuous, unwrapped chi(t).
TEST(Vkc, ContinuousAcrossASequence) {
  const Vkc v = make(kCylindrical);
  Eigen::VectorXd chi = Eigen::VectorXd::Zero(6);
  Eigen::VectorXd expected(6);
  const int steps = 4000;
  for (int k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) / steps;
    expected << 0.3 * std::sin(3 * t), 4 * M_PI * t, 0.5 + 0.2 * std::cos(5 * t),
        3 * M_PI * t, 0.8 * std::sin(7 * t), -5 * M_PI * t + 0.1;
    Eigen::Isometry3d T;
    (void)v.forward(expected, T);
    if (k == 0) chi = expected;
    const Eigen::VectorXd prev = chi;
    ASSERT_TRUE(v.inverse(T, chi).ok());
    ASSERT_LT((chi - expected).cwiseAbs().maxCoeff(), 1e-9) << "step " << k;
    ASSERT_LT((chi - prev).cwiseAbs().maxCoeff(), 0.05) << "step " << k;
  }
}

// o2 on the cylinder's axis: the angle around it is free and keeps the previous value.
TEST(Vkc, OnTheAxisTheAngleKeepsItsPreviousValue) {
  const Vkc v = make(kCylindrical);
  Eigen::VectorXd chi(6);
  chi << 0.4, 2.0, 0.0, 0.3, -0.2, 0.1;
  Eigen::Isometry3d T;
  (void)v.forward(chi, T);
  Eigen::VectorXd sol(6);
  sol << 0.0, 2.05, 0.1, 0.0, 0.0, 0.0;
  ASSERT_TRUE(v.inverse(T, sol).ok());
  EXPECT_NEAR(sol[1], 2.05, 1e-12);
  Eigen::Isometry3d back;
  (void)v.forward(sol, back);
  EXPECT_LT(pose_error(back, T), 1e-9);
}

// o2 passing the axis 1 um from it, along a straight line, 2 um per call: the exact angle turns
// by pi within a few calls. Inside kVkcAxisHoldRadius the angle is held, the radius changes sign
// through 0, and every coordinate changes by at most the motion's own size per call; out of the
// blend radius the solution is exact again (the other branch: angle + pi, negative radius), and
// on the way the residual stays below the distance from the axis.
TEST(Vkc, PassingCloseToTheAxisKeepsTheAngleContinuous) {
  const Vkc v = make(kCylindrical);
  Eigen::VectorXd chi(6);
  chi << 0.1, 0.3, 0.0, 0.2, -0.1, 0.4;
  const double d = 1e-6, step = 2e-6;
  const Eigen::Vector2d dir(std::cos(0.3), std::sin(0.3)), perp(-std::sin(0.3), std::cos(0.3));
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  bool started = false;
  double largest_step = 0.0;
  for (int k = -150; k <= 150; ++k) {
    const Eigen::Vector2d xy = -k * step * dir + d * perp;  // from +dir side to -dir side
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R;
    T.translation() << xy.x(), xy.y(), 0.1;
    const Eigen::VectorXd prev = chi;
    const VkcIkResult res = v.inverse(T, chi);
    ASSERT_TRUE(res.ok()) << k << " " << res.position_error;
    ASSERT_LE(res.position_error, xy.norm() + 1e-9) << k;
    if (started) largest_step = std::max(largest_step, (chi - prev).cwiseAbs().maxCoeff());
    started = true;
    Eigen::Isometry3d back;
    (void)v.forward(chi, back);
    EXPECT_NEAR((back.translation() - T.translation()).norm(), res.position_error, 1e-12);
    if (xy.norm() >= kVkcAxisBlendRadius) {
      EXPECT_LT(pose_error(back, T), 1e-9) << k;
    }
  }
  EXPECT_LT(largest_step, 0.05);
  // Ends on the far side, exact: the same angle (nearest branch) with a negative radius.
  EXPECT_NEAR(chi[1], 0.3 + std::atan2(-d, 150 * step), 1e-9);
  EXPECT_LT(chi[2], -2e-4);
}

TEST(Vkc, UnderActuatedChainReportsUnreachable) {
  const Vkc v = make({P::TransZ, P::RotZ, P::TransX, P::RotX, P::RotY});
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.5, 0.0, 0.2);  // needs a yaw the chain lacks here
  Eigen::VectorXd chi = Eigen::VectorXd::Zero(5);
  const VkcIkResult r = v.inverse(T, chi);
  EXPECT_EQ(r.status, VkcStatus::Unreachable);
  EXPECT_GT(r.rotation_error, 1e-3);
}

TEST(Vkc, SizeAndValueErrors) {
  const Vkc v = make(kCylindrical);
  Eigen::VectorXd chi = Eigen::VectorXd::Zero(5);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  EXPECT_EQ(v.inverse(T, chi).status, VkcStatus::WrongSize);
  EXPECT_EQ(v.forward(chi, T), VkcStatus::WrongSize);
  chi = Eigen::VectorXd::Zero(6);
  T.translation().x() = std::nan("");
  EXPECT_EQ(v.inverse(T, chi).status, VkcStatus::NotFinite);
  EXPECT_FALSE(Vkc::create({}).has_value());
}

TEST(Vkc, EvaluationAllocatesNothing) {
  const Vkc cyl = make(kCylindrical);
  const Vkc gen = make(kChains[2]);
  Eigen::VectorXd chi(6), sol(6);
  chi << 0.1, 0.2, 0.7, 0.3, 0.4, 0.5;
  Matrix6X J(6, 6);
  Eigen::Isometry3d T;
  bool ok = true;
  testing::AllocationCounter counter;
  for (int k = 0; k < 10; ++k) {
    ok &= cyl.forward(chi, T) == VkcStatus::Ok;
    sol = chi;
    sol[1] += 0.1;
    ok &= cyl.inverse(T, sol).ok();
    ok &= cyl.jacobian(sol, J) == VkcStatus::Ok;
    ok &= gen.forward(chi, T) == VkcStatus::Ok;
    sol = chi;
    sol[0] += 0.05;
    ok &= gen.inverse(T, sol).ok();
  }
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_TRUE(ok);
}

// ---- the rank check used by verification ----

std::string problems(const std::vector<std::string>& chain) {
  std::string out;
  for (const ChainProblem& p : check_vkc_chain(chain)) {
    out += p.message;
    if (!p.help.empty()) out += " [help: " + p.help + "]";
    out += "\n";
  }
  return out;
}

TEST(VkcCheck, ThePapersChainIsFine) {
  EXPECT_EQ(problems({"TransZ", "RotZ", "TransX", "RotX", "RotY", "RotZ"}), "");
  EXPECT_EQ(problems({"TransX", "TransY", "TransZ", "RotX", "RotY", "RotX"}), "");
  // redundant but spanning
  EXPECT_EQ(problems({"TransZ", "RotZ", "TransX", "RotX", "RotY", "RotZ", "TransX"}), "");
}

TEST(VkcCheck, IdenticalConsecutiveSegmentsAsInThePaper) {
  EXPECT_EQ(problems({"RotZ", "RotZ", "TransX", "RotX", "RotY", "RotZ"}),
            "identical consecutive chain segments (1-2) [help: the second RotZ adds no motion: remove it]\n");
  const auto p = check_vkc_chain(std::vector<std::string>{"TransZ", "RotZ", "RotZ", "RotZ", "TransX", "RotY"});
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].message, "identical consecutive chain segments (2-4)");
  EXPECT_EQ(p[0].first, 2);
  EXPECT_EQ(p[0].last, 4);
}

TEST(VkcCheck, ChainsThatCannotSpanSixDimensions) {
  EXPECT_EQ(check_vkc_chain(std::vector<std::string>{"TransZ", "RotZ", "TransX", "RotX", "RotY"})[0].message,
            "chain spans only a 5-D relative motion (needs 6): TransZ RotZ TransX RotX RotY");
  // six segments, no duplicates, but translation and rotation about x only
  EXPECT_EQ(check_vkc_chain(std::vector<std::string>{"TransX", "RotX", "TransX", "RotX", "TransX", "RotX"})[0].message,
            "chain spans only a 2-D relative motion (needs 6): TransX RotX TransX RotX TransX RotX");
  // three rotations about one point and two translations
  EXPECT_EQ(check_vkc_chain(std::vector<std::string>{"RotX", "RotY", "RotZ", "TransX", "TransY"})[0].message,
            "chain spans only a 5-D relative motion (needs 6): RotX RotY RotZ TransX TransY");
  EXPECT_EQ(vkc_generic_rank(kCylindrical), 6);
}

TEST(VkcCheck, UnknownSegmentWithSuggestion) {
  EXPECT_EQ(problems({"TransZ", "RotZ", "TransX", "RotX", "RoY", "RotZ"}),
            "unknown chain segment 'RoY' (valid: TransX, TransY, TransZ, RotX, RotY, RotZ) [help: did "
            "you mean 'RotY'?]\n");
}

}  // namespace
}  // namespace itasc::kinematics
