// One control cycle of the drawer example (examples/open_drawer, reaching phase: the
// cylindrical VKC task at priority 1, joint-limit avoidance at 2, the posture task at 3, the
// pull task measured but disabled), against the same cycle computed the way the original iTaSC
// did, in the same run:
//   DrawerCycle/itasc     driver read, Engine::update() (FK of the PR2 and the cupboard, both
//                         VKCs (closed-form IK, J_f), rows, WDLS, velocity limits, generators,
//                         monitors), driver write: the loop `itasc run` runs.
//   DrawerCycle/baseline  KDL ChainFkSolverPos_recursive + ChainJntToJacSolver for the robot,
//                         KDL chains for the cupboard and both VKCs (ChainIkSolverPos_LMA from
//                         the previous chi_f, ChainJntToJacSolver for J_f), dynamic Eigen
//                         matrices, pseudo-inverses and the WDLS formulas of docs/design.md
//                         (Solvers, WDLS) with KDL's svd_eigen_HH (as the original solver); the
//                         same generator, controller and integration.
//   DrawerCycle/baseline_closed_form  the same, but chi_f of both VKCs in closed form (what a
//                         careful KDL user writes for the cylindrical and the Cartesian chain:
//                         atan2/asin of the relative pose, the branch nearest the previous chi_f)
//                         instead of the iterative LMA; J_f still from ChainJntToJacSolver.
// Each also reports the median and 99th percentile of single cycles and cycles per second.
#include <benchmark/benchmark.h>

#include <Eigen/SVD>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/tree.hpp>
#include <kdl/utilities/svd_eigen_HH.hpp>
#include <kdl_parser/kdl_parser.hpp>
#include <limits>
#include <memory>

#include "itasc/core/diagnostic.hpp"
#include "itasc/core/source.hpp"
#include "itasc/kinematics/model.hpp"
#include "itasc/kinematics/urdf_files.hpp"
#include "itasc/model/model.hpp"
#include "itasc/runtime/components.hpp"
#include "itasc/runtime/driver.hpp"
#include "itasc/runtime/engine.hpp"
#include "ratio.hpp"

namespace {

namespace rt = itasc::runtime;
namespace kin = itasc::kinematics;
using Clock = std::chrono::steady_clock;

ITASC_BENCH_TARGET("DrawerCycle", 10.0);

constexpr int kRestartEvery = 3000;  // cycles of reaching before the scene is put back

struct Deployed {
  itasc::model::Model model;
  std::unique_ptr<rt::Engine> engine;
  std::unique_ptr<rt::Driver> driver;
  rt::Measured measured;
  rt::Command command;
  std::vector<double> q0;

  static Deployed& get() {
    static Deployed d = make();
    return d;
  }
  static Deployed make() {
    itasc::Diagnostics diags;
    itasc::model::LoadOptions lo;
    static const itasc::model::Catalog catalog = rt::runtime_catalog();
    lo.catalog = &catalog;
    auto m = itasc::model::load_and_check(
        std::string(ITASC_SOURCE_DIR) + "/examples/02_open_drawer/app.lua", lo, diags);
    if (!m) std::abort();
    Deployed d{std::move(*m), nullptr, nullptr, {}, {}, {}};
    rt::DeployOptions o;
    o.load_statecharts = false;  // no events in this phase: no statechart step either
    d.engine = rt::Engine::deploy(d.model, o, diags);
    if (!d.engine) std::abort();
    d.driver = rt::make_driver(*d.engine, diags);
    d.measured = d.engine->make_measured();
    d.command = d.engine->make_command();
    if (!d.driver || !d.driver->open(d.measured, diags)) std::abort();
    if (!d.engine->start(d.measured).ok()) std::abort();
    (void)d.engine->set_task_enabled("open_drawer", false);
    d.q0.assign(d.engine->q().begin(), d.engine->q().end());
    d.restart();
    return d;
  }
  // One period of the loop `itasc run` runs.
  rt::Status cycle() noexcept {
    rt::Status s = driver->read(measured);
    if (!s.ok()) return s;
    s = engine->update(measured, command);
    if (!s.ok()) return s;
    return driver->write(command, engine->driver_view());
  }
  void restart() {
    (void)static_cast<rt::SimulationDriver&>(*driver).set_positions(q0);
    (void)engine->set_configuration(q0);
    (void)engine->start_generator("approach_trajectory_generator");
    (void)engine->start_generator("desired_joint_config_generator");
  }
};

void report(benchmark::State& state, std::vector<double>& ns) {
  if (ns.empty()) return;
  std::sort(ns.begin(), ns.end());
  const double p50 = ns[ns.size() / 2];
  const double p99 = ns[std::min(ns.size() - 1, ns.size() * 99 / 100)];
  state.counters["p50_us"] = p50 / 1e3;
  state.counters["p99_us"] = p99 / 1e3;
  state.counters["cycles_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void DrawerCycleItasc(benchmark::State& state) {
  Deployed& d = Deployed::get();
  d.restart();
  std::vector<double> ns;
  ns.reserve(1 << 20);
  int k = 0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    const rt::Status r = d.cycle();
    const auto t1 = Clock::now();
    if (!r.ok()) {
      state.SkipWithError(r.reason);
      break;
    }
    if (ns.size() < ns.capacity())
      ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
    if (++k == kRestartEvery) {
      state.PauseTiming();
      d.restart();
      k = 0;
      state.ResumeTiming();
    }
  }
  report(state, ns);
}
BENCHMARK(DrawerCycleItasc)->Name("DrawerCycle/itasc");

// ---------------------------------------------------------------------------------------------
// The baseline: the same cycle with KDL and dynamic Eigen, as the original iTaSC computed it.

KDL::Chain vkc_chain(const std::vector<int>& prims) {
  // 0..2: TransX..Z, 3..5: RotX..Z, each about/along the moved frame's own axis.
  KDL::Chain c;
  for (int p : prims) {
    const KDL::Joint::JointType t[] = {KDL::Joint::TransX, KDL::Joint::TransY, KDL::Joint::TransZ,
                                       KDL::Joint::RotX,   KDL::Joint::RotY,   KDL::Joint::RotZ};
    c.addSegment(KDL::Segment(KDL::Joint(t[p])));
  }
  return c;
}

// The original's SVD: KDL's Householder SVD, as ChainIkSolverVel_wdls and the original
// WDLSPriorVelSolver use it (singular values in decreasing order), on dynamic matrices.
struct KdlSvd {
  Eigen::MatrixXd U, V;
  Eigen::VectorXd S;
  explicit KdlSvd(const Eigen::MatrixXd& M)
      : U(Eigen::MatrixXd::Zero(M.rows(), M.cols())),
        V(Eigen::MatrixXd::Zero(M.cols(), M.cols())),
        S(Eigen::VectorXd::Zero(M.cols())) {
    Eigen::VectorXd tmp = Eigen::VectorXd::Zero(M.cols());
    KDL::svd_eigen_HH(M, U, S, V, tmp);
  }
};

Eigen::MatrixXd pinv(const Eigen::MatrixXd& M, double threshold) {
  const KdlSvd svd(M);
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(M.cols(), M.rows());
  for (int k = 0; k < svd.S.size(); ++k) {
    if (svd.S[k] > threshold) out += svd.V.col(k) * (1.0 / svd.S[k]) * svd.U.col(k).transpose();
  }
  return out;
}

Eigen::Isometry3d to_eigen(const KDL::Frame& F) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = F.M(r, c);
    T.translation()[r] = F.p[r];
  }
  return T;
}

// XYZ Euler angles (Rx(d) Ry(e) Rz(f) = R) on the branch nearest prev (d, e, f).
void euler_xyz_nearest(const KDL::Rotation& R, double prev_d, double prev_e, double prev_f,
                       double& d, double& e, double& f) {
  const auto unwrap = [](double a, double ref) {
    return a + 2 * M_PI * std::round((ref - a) / (2 * M_PI));
  };
  const double s_e = std::clamp(R(0, 2), -1.0, 1.0);
  double best = std::numeric_limits<double>::infinity();
  for (int branch = 0; branch < 2; ++branch) {
    // cos(e) > 0 on the first branch, < 0 on the second (e -> pi - e, d and f turn by pi).
    const double ee = unwrap(branch == 0 ? std::asin(s_e) : M_PI - std::asin(s_e), prev_e);
    const double sign = branch == 0 ? 1.0 : -1.0;
    const double dd = unwrap(std::atan2(-sign * R(1, 2), sign * R(2, 2)), prev_d);
    const double ff = unwrap(std::atan2(-sign * R(0, 1), sign * R(0, 0)), prev_f);
    const double dist = std::abs(dd - prev_d) + std::abs(ee - prev_e) + std::abs(ff - prev_f);
    if (dist < best) best = dist, d = dd, e = ee, f = ff;
  }
}

// chi_f of TransZ RotZ TransX RotX RotY RotZ (the cylindrical chain: height a, angle b, radius c
// of o2's origin around o1's z axis, then XYZ Euler angles of o2 in the rotated frame).
void cylindrical_closed_form(const KDL::Frame& T, KDL::JntArray& chi) {
  const double r = std::hypot(T.p.x(), T.p.y());
  double b = chi(1), c = chi(2);
  if (r > 1e-12) {
    // The radius keeps the sign it had (both (b, c) and (b + pi, -c) reach the same point).
    const double sc = c < 0 ? -1.0 : 1.0;
    const double bb = std::atan2(sc * T.p.y(), sc * T.p.x());
    b = bb + 2 * M_PI * std::round((chi(1) - bb) / (2 * M_PI));
    c = sc * r;
  }
  const KDL::Rotation Rp = KDL::Rotation::RotZ(-b) * T.M;
  double d, e, f;
  euler_xyz_nearest(Rp, chi(3), chi(4), chi(5), d, e, f);
  chi(0) = T.p.z(), chi(1) = b, chi(2) = c, chi(3) = d, chi(4) = e, chi(5) = f;
}

// chi_f of TransX TransY TransZ RotX RotY RotZ: o2's origin, then XYZ Euler angles.
void cartesian_closed_form(const KDL::Frame& T, KDL::JntArray& chi) {
  double d, e, f;
  euler_xyz_nearest(T.M, chi(3), chi(4), chi(5), d, e, f);
  chi(0) = T.p.x(), chi(1) = T.p.y(), chi(2) = T.p.z(), chi(3) = d, chi(4) = e, chi(5) = f;
}

struct Baseline {
  bool closed_form = false;  // chi_f in closed form instead of ChainIkSolverPos_LMA
  int n = 17;
  KDL::Chain arm, cupboard_to_handle;
  std::vector<int> arm_q;  // the arm chain's joints in the stacked q
  std::unique_ptr<KDL::ChainFkSolverPos_recursive> arm_fk, cup_fk;
  std::unique_ptr<KDL::ChainJntToJacSolver> arm_jac;
  struct Vkc {
    KDL::Chain chain;
    std::unique_ptr<KDL::ChainIkSolverPos_LMA> ik;
    std::unique_ptr<KDL::ChainJntToJacSolver> jac;
    KDL::JntArray chi;
  };
  Vkc pull, open;
  KDL::Frame world_T_cupboard;
  std::vector<double> lower, upper, vmax, scale, q_pref;
  std::unique_ptr<rt::NAxesGeneratorPos> gen;
  std::vector<double> q;
  double q_drawer = 0.0;

  static Baseline& get(bool closed_form) {
    static Baseline lma = make(false);
    static Baseline cf = make(true);
    return closed_form ? cf : lma;
  }
  static Baseline make(bool closed_form) {
    Deployed& d = Deployed::get();
    Baseline b;
    b.closed_form = closed_form;
    itasc::Diagnostics diags;
    const std::string pr2 = itasc::data_dir() + "/robots/pr2.urdf";
    const std::string cup = itasc::data_dir() + "/robots/cupboard.urdf";
    KDL::Tree tree, cup_tree;
    kdl_parser::treeFromFile(pr2, tree);
    kdl_parser::treeFromFile(cup, cup_tree);
    tree.getChain("base_footprint", "r_gripper_tool_frame", b.arm);
    cup_tree.getChain("cupboard", "handle", b.cupboard_to_handle);
    const kin::Model* km = kin::cached_model(pr2, diags);
    const auto names = km->q_names();
    for (const KDL::Segment& s : b.arm.segments) {
      if (s.getJoint().getType() == KDL::Joint::None) continue;
      for (std::size_t i = 0; i < names.size(); ++i) {
        if (names[i] == s.getJoint().getName()) b.arm_q.push_back(static_cast<int>(i));
      }
    }
    b.arm_fk = std::make_unique<KDL::ChainFkSolverPos_recursive>(b.arm);
    b.arm_jac = std::make_unique<KDL::ChainJntToJacSolver>(b.arm);
    b.cup_fk = std::make_unique<KDL::ChainFkSolverPos_recursive>(b.cupboard_to_handle);
    for (Vkc* v : {&b.pull, &b.open}) {
      v->chain = v == &b.pull ? vkc_chain({2, 5, 0, 3, 4, 5}) : vkc_chain({0, 1, 2, 3, 4, 5});
      v->ik = std::make_unique<KDL::ChainIkSolverPos_LMA>(v->chain, 1e-10, 500, 1e-15);
      v->jac = std::make_unique<KDL::ChainJntToJacSolver>(v->chain);
      v->chi = KDL::JntArray(6);
    }
    b.world_T_cupboard = KDL::Frame(KDL::Vector(0.8, 0.0, 0.0));
    const auto lo = d.engine->lower_limits(), hi = d.engine->upper_limits();
    b.lower.assign(lo.begin(), lo.end());
    b.upper.assign(hi.begin(), hi.end());
    for (int i = 0; i < b.n; ++i) {
      b.vmax.push_back(km->velocity_limits()[i]);
      b.scale.push_back(names[i] == "torso_lift_joint" ? 1.0 / std::sqrt(1000.0) : 1.0);
    }
    b.q_pref = b.q = d.q0;
    b.restart();
    return b;
  }

  void restart() {
    q = Deployed::get().q0;
    q_drawer = 0.0;
    pull.chi.data.setZero();
    measure();
    gen = std::make_unique<rt::NAxesGeneratorPos>(std::vector<double>{0.1, 0.5, 0.1, 0.5, 0.5, 0.5},
                                                  std::vector<double>{0.2, 1.0, 0.2, 1.0, 1.0, 1.0},
                                                  std::vector<double>(6, 0.0));
    std::vector<double> y(pull.chi.data.data(), pull.chi.data.data() + 6);
    if (!gen->start(y).ok()) std::abort();
  }

  KDL::Frame gripper, handle;
  void measure() {
    KDL::JntArray qa(static_cast<unsigned>(arm_q.size()));
    for (std::size_t i = 0; i < arm_q.size(); ++i) qa(static_cast<unsigned>(i)) = q[arm_q[i]];
    arm_fk->JntToCart(qa, gripper);
    KDL::JntArray qc(1);
    qc(0) = q_drawer;
    cup_fk->JntToCart(qc, handle);
    handle = world_T_cupboard * handle;
    for (Vkc* v : {&pull, &open}) {
      const KDL::Frame o1 = v == &pull ? handle : world_T_cupboard;
      if (closed_form) {
        if (v == &pull) {
          cylindrical_closed_form(o1.Inverse() * gripper, v->chi);
        } else {
          cartesian_closed_form(o1.Inverse() * gripper, v->chi);
        }
        continue;
      }
      KDL::JntArray out(6);
      v->ik->CartToJnt(v->chi, o1.Inverse() * gripper, out);
      v->chi = out;
    }
  }

  // One cycle; returns the joint velocities sent.
  Eigen::VectorXd cycle(double dt) {
    measure();
    // Robot Jacobian of the gripper (about its origin, base = world), in the stacked columns.
    KDL::JntArray qa(static_cast<unsigned>(arm_q.size()));
    for (std::size_t i = 0; i < arm_q.size(); ++i) qa(static_cast<unsigned>(i)) = q[arm_q[i]];
    KDL::Jacobian Ja(static_cast<unsigned>(arm_q.size()));
    arm_jac->JntToJac(qa, Ja);
    Eigen::MatrixXd J2 = Eigen::MatrixXd::Zero(6, n);
    for (std::size_t i = 0; i < arm_q.size(); ++i)
      J2.col(arm_q[i]) = Ja.data.col(static_cast<int>(i));
    Eigen::MatrixXd J1 = Eigen::MatrixXd::Zero(6, n);  // the handle does not move with q
    // J_f of the VKC in world coordinates, H its thresholded pseudo-inverse.
    KDL::Jacobian Jf(6);
    pull.jac->JntToJac(pull.chi, Jf);
    const Eigen::Isometry3d T1 = to_eigen(handle);
    Eigen::MatrixXd Jfw(6, 6);
    Jfw.topRows(3) = T1.linear() * Jf.data.topRows(3);
    Jfw.bottomRows(3) = T1.linear() * Jf.data.bottomRows(3);
    const Eigen::MatrixXd H = pinv(Jfw, 1e-6);
    Eigen::MatrixXd A1 = H * (J2 - J1);
    // Controllers.
    Eigen::VectorXd y = pull.chi.data, yd(6), ff(6);
    for (int i = 0; i < 6; ++i) {
      yd[i] = gen->position()[i];
      ff[i] = gen->velocity()[i];
    }
    Eigen::VectorXd ydot1 = ff + 2.0 * (yd - y);
    // Joint-limit avoidance rows, only the joints inside the band.
    std::vector<int> jl;
    std::vector<double> jl_ydot, jl_w;
    for (int i = 0; i < n; ++i) {
      const double lo = lower[i], hi = upper[i];
      if (!std::isfinite(lo) || !std::isfinite(hi)) continue;
      const double m = std::min(0.15, 0.25 * (hi - lo));
      double boundary = q[i], depth = 0.0;
      if (q[i] < lo + m) {
        boundary = lo + m;
        depth = (lo + m - q[i]) / m;
      } else if (q[i] > hi - m) {
        boundary = hi - m;
        depth = (q[i] - (hi - m)) / m;
      }
      if (depth <= 0.0) continue;
      jl.push_back(i);
      jl_ydot.push_back(2.0 * (boundary - q[i]));
      jl_w.push_back(std::min(depth, 1.0) * std::min(depth, 1.0));
    }
    Eigen::MatrixXd A2 = Eigen::MatrixXd::Zero(static_cast<int>(jl.size()), n);
    Eigen::VectorXd y2(static_cast<int>(jl.size())), w2(static_cast<int>(jl.size()));
    for (std::size_t k = 0; k < jl.size(); ++k) {
      A2(static_cast<int>(k), jl[k]) = 1.0;
      y2[static_cast<int>(k)] = jl_ydot[k];
      w2[static_cast<int>(k)] = jl_w[k];
    }
    Eigen::MatrixXd A3 = Eigen::MatrixXd::Identity(n, n);
    Eigen::VectorXd y3(n);
    for (int i = 0; i < n; ++i) y3[i] = 0.5 * (q_pref[i] - q[i]);
    // Joint weights as a change of variables (the same as the engine).
    Eigen::VectorXd s = Eigen::Map<const Eigen::VectorXd>(scale.data(), n);
    struct L {
      Eigen::MatrixXd A;
      Eigen::VectorXd ydot, w;
    };
    std::vector<L> levels{{A1 * s.asDiagonal(), ydot1, Eigen::VectorXd::Ones(6)},
                          {A2 * s.asDiagonal(), y2, w2},
                          {A3 * s.asDiagonal(), y3, Eigen::VectorXd::Ones(n)}};
    // WDLS (docs/design.md, Solvers), dynamic: Wq = I in the scaled variables.
    Eigen::VectorXd z = Eigen::VectorXd::Zero(n);
    Eigen::MatrixXd P = Eigen::MatrixXd::Identity(n, n);
    const double d = 1.0 / 5.75;
    for (const L& l : levels) {
      if (l.A.rows() == 0) continue;
      const Eigen::MatrixXd Ap = l.A * P;
      const Eigen::VectorXd Ly = l.w.cwiseSqrt();
      const Eigen::VectorXd ydc = l.ydot - l.A * z;
      const KdlSvd svd(Ly.asDiagonal() * Ap);
      const Eigen::VectorXd& sv = svd.S;
      const double smin = sv[std::min(l.A.rows(), l.A.cols()) - 1];
      double lambda = 0.0;
      if (smin <= d / 2) {
        lambda = d / 2;
      } else if (smin < d) {
        lambda = std::sqrt(smin * (d - smin));
      }
      Eigen::VectorXd gain = Eigen::VectorXd::Zero(svd.V.cols());
      for (int k = 0; k < sv.size(); ++k) gain[k] = sv[k] / (sv[k] * sv[k] + lambda * lambda);
      z += svd.V * gain.asDiagonal() * svd.U.transpose() * Ly.asDiagonal() * ydc;
      P -= pinv(Ap, 1e-9) * Ap;
    }
    Eigen::VectorXd qdot = s.cwiseProduct(z);
    double sc = 1.0;
    for (int i = 0; i < n; ++i) {
      if (std::abs(qdot[i]) * sc > vmax[i]) sc = vmax[i] / std::abs(qdot[i]);
    }
    qdot *= sc;
    for (int i = 0; i < n; ++i) q[i] = std::clamp(q[i] + qdot[i] * dt, lower[i], upper[i]);
    (void)gen->step(dt);  // the same generator as the engine's, its status checked there
    return qdot;
  }
};

void DrawerCycleBaseline(benchmark::State& state, bool closed_form) {
  Baseline& b = Baseline::get(closed_form);
  b.restart();
  {
    // Both compute the same cycle: from the same state, the same joint velocities.
    Deployed& d = Deployed::get();
    d.restart();
    (void)d.cycle();
    const Eigen::VectorXd qdot = b.cycle(0.001);
    double diff = 0.0;
    for (int i = 0; i < b.n; ++i) diff = std::max(diff, std::abs(qdot[i] - d.engine->qdot()[i]));
    state.counters["qdot_diff"] = diff;
    if (diff > 1e-6) state.SkipWithError("the baseline does not compute the engine's cycle");
    b.restart();
    d.restart();
  }
  std::vector<double> ns;
  ns.reserve(1 << 18);
  int k = 0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    const Eigen::VectorXd qdot = b.cycle(0.001);
    const auto t1 = Clock::now();
    benchmark::DoNotOptimize(qdot.data());
    if (ns.size() < ns.capacity())
      ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
    if (++k == kRestartEvery) {
      state.PauseTiming();
      b.restart();
      k = 0;
      state.ResumeTiming();
    }
  }
  report(state, ns);
}
BENCHMARK_CAPTURE(DrawerCycleBaseline, lma, false)->Name("DrawerCycle/baseline");
BENCHMARK_CAPTURE(DrawerCycleBaseline, closed_form, true)->Name("DrawerCycle/baseline_closed_form");

}  // namespace
