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
#include <cstdio>
#include <cstdlib>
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
#include "synthetic.hpp"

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
  std::vector<std::string> generators;  // started again by restart()

  // The drawer example.
  static Deployed& get() {
    static Deployed d =
        make(std::string(ITASC_SOURCE_DIR) + "/examples/02_open_drawer/app.lua", {"open_drawer"},
             {"approach_trajectory_generator", "desired_joint_config_generator"});
    return d;
  }
  // Two PR2s before two cupboards (bench/synthetic.hpp), the same phase for both.
  static Deployed& two() {
    static Deployed d = [] {
      Deployed t = make(itasc::bench::write_two_pr2_app(), {"open_a", "open_b"},
                        {"approach_a", "posture_a", "approach_b", "posture_b"});
      // Both robots start where the drawer's does (the driver's initial_positions name the
      // joints of one robot only).
      const std::vector<double>& one = get().q0;
      for (std::size_t i = 0; i < t.q0.size(); ++i) t.q0[i] = one[i % one.size()];
      t.restart();
      return t;
    }();
    return d;
  }
  static Deployed make(const std::string& app, const std::vector<std::string>& disabled,
                       std::vector<std::string> generators) {
    itasc::Diagnostics diags;
    itasc::model::LoadOptions lo;
    static const itasc::model::Catalog catalog = rt::runtime_catalog();
    lo.catalog = &catalog;
    auto m = itasc::model::load_and_check(app, lo, diags);
    if (!m) {
      std::fprintf(stderr, "%s", itasc::bench::errors_of(diags).c_str());
      std::abort();
    }
    Deployed d{std::move(*m), nullptr, nullptr, {}, {}, {}, std::move(generators)};
    rt::DeployOptions o;
    o.load_statecharts = false;  // no events in this phase: no statechart step either
    d.engine = rt::Engine::deploy(d.model, o, diags);
    if (!d.engine) std::abort();
    d.driver = rt::make_driver(*d.engine, diags);
    d.measured = d.engine->make_measured();
    d.command = d.engine->make_command();
    if (!d.driver || !d.driver->open(d.measured, diags)) std::abort();
    if (!d.engine->start(d.measured).ok()) std::abort();
    for (const std::string& t : disabled)
      if (!d.engine->set_task_enabled(t, false).ok()) std::abort();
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
    for (const std::string& g : generators) (void)engine->start_generator(g);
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

void CycleItasc(benchmark::State& state, Deployed& d) {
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
void DrawerCycleItasc(benchmark::State& state) { CycleItasc(state, Deployed::get()); }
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

// The baseline for one or more PR2s, each before its own cupboard (robot r's joints at 17 r in
// the stacked q, as the engine stacks them): every robot's pull_drawer_handle at priority 1 (rows
// stacked in robot order), their joint-limit rows at 2, the posture of every joint at 3.
struct Baseline {
  bool closed_form = false;  // chi_f in closed form instead of ChainIkSolverPos_LMA
  int n = 0;
  const Deployed* deployed = nullptr;
  struct Vkc {
    KDL::Chain chain;
    std::unique_ptr<KDL::ChainIkSolverPos_LMA> ik;
    std::unique_ptr<KDL::ChainJntToJacSolver> jac;
    KDL::JntArray chi;
  };
  struct Part {  // one robot and its cupboard
    KDL::Chain arm, cupboard_to_handle;
    std::vector<int> arm_q;  // the arm chain's joints in the stacked q
    std::unique_ptr<KDL::ChainFkSolverPos_recursive> arm_fk, cup_fk;
    std::unique_ptr<KDL::ChainJntToJacSolver> arm_jac;
    Vkc pull, open;
    KDL::Frame world_T_robot, world_T_cupboard;
    std::unique_ptr<rt::NAxesGeneratorPos> gen;
    double q_drawer = 0.0;
    KDL::Frame gripper, handle;
  };
  std::vector<Part> parts;
  std::vector<double> lower, upper, vmax, scale, q_pref;
  std::vector<double> q;

  static Baseline& get(bool closed_form) {
    static Baseline lma = make(Deployed::get(), {0.0}, false);
    static Baseline cf = make(Deployed::get(), {0.0}, true);
    return closed_form ? cf : lma;
  }
  // The two-robot scene (write_two_pr2_app: robot and cupboard b 3 m to the left of a).
  static Baseline& two(bool closed_form) {
    static Baseline lma = make(Deployed::two(), {0.0, 3.0}, false);
    static Baseline cf = make(Deployed::two(), {0.0, 3.0}, true);
    return closed_form ? cf : lma;
  }
  static Baseline make(const Deployed& d, const std::vector<double>& y_offsets, bool closed_form) {
    Baseline b;
    b.closed_form = closed_form;
    b.deployed = &d;
    itasc::Diagnostics diags;
    const std::string pr2 = itasc::data_dir() + "/robots/pr2.urdf";
    const std::string cup = itasc::data_dir() + "/robots/cupboard.urdf";
    KDL::Tree tree, cup_tree;
    kdl_parser::treeFromFile(pr2, tree);
    kdl_parser::treeFromFile(cup, cup_tree);
    const kin::Model* km = kin::cached_model(pr2, diags);
    const auto names = km->q_names();
    const int per_robot = km->nq();
    b.parts.resize(y_offsets.size());
    for (std::size_t r = 0; r < y_offsets.size(); ++r) {
      Part& p = b.parts[r];
      tree.getChain("base_footprint", "r_gripper_tool_frame", p.arm);
      cup_tree.getChain("cupboard", "handle", p.cupboard_to_handle);
      for (const KDL::Segment& s : p.arm.segments) {
        if (s.getJoint().getType() == KDL::Joint::None) continue;
        for (std::size_t i = 0; i < names.size(); ++i) {
          if (names[i] == s.getJoint().getName())
            p.arm_q.push_back(static_cast<int>(r) * per_robot + static_cast<int>(i));
        }
      }
      p.arm_fk = std::make_unique<KDL::ChainFkSolverPos_recursive>(p.arm);
      p.arm_jac = std::make_unique<KDL::ChainJntToJacSolver>(p.arm);
      p.cup_fk = std::make_unique<KDL::ChainFkSolverPos_recursive>(p.cupboard_to_handle);
      for (Vkc* v : {&p.pull, &p.open}) {
        v->chain = v == &p.pull ? vkc_chain({2, 5, 0, 3, 4, 5}) : vkc_chain({0, 1, 2, 3, 4, 5});
        v->ik = std::make_unique<KDL::ChainIkSolverPos_LMA>(v->chain, 1e-10, 500, 1e-15);
        v->jac = std::make_unique<KDL::ChainJntToJacSolver>(v->chain);
        v->chi = KDL::JntArray(6);
      }
      p.world_T_robot = KDL::Frame(KDL::Vector(0.0, y_offsets[r], 0.0));
      p.world_T_cupboard = KDL::Frame(KDL::Vector(0.8, y_offsets[r], 0.0));
    }
    b.n = per_robot * static_cast<int>(y_offsets.size());
    if (static_cast<int>(d.q0.size()) != b.n) std::abort();
    const auto lo = d.engine->lower_limits(), hi = d.engine->upper_limits();
    b.lower.assign(lo.begin(), lo.end());
    b.upper.assign(hi.begin(), hi.end());
    for (int i = 0; i < b.n; ++i) {
      b.vmax.push_back(km->velocity_limits()[i % per_robot]);
      b.scale.push_back(names[static_cast<std::size_t>(i % per_robot)] == "torso_lift_joint"
                            ? 1.0 / std::sqrt(1000.0)
                            : 1.0);
    }
    // Every robot's preferred configuration: the drawer's (desired_jnt_config.cpf).
    const std::vector<double>& pref = Deployed::get().q0;
    for (int i = 0; i < b.n; ++i) b.q_pref.push_back(pref[static_cast<std::size_t>(i % per_robot)]);
    b.restart();
    return b;
  }

  void restart() {
    q = deployed->q0;
    for (Part& p : parts) {
      p.q_drawer = 0.0;
      p.pull.chi.data.setZero();
    }
    measure();
    for (Part& p : parts) {
      p.gen = std::make_unique<rt::NAxesGeneratorPos>(
          std::vector<double>{0.1, 0.5, 0.1, 0.5, 0.5, 0.5},
          std::vector<double>{0.2, 1.0, 0.2, 1.0, 1.0, 1.0}, std::vector<double>(6, 0.0));
      std::vector<double> y(p.pull.chi.data.data(), p.pull.chi.data.data() + 6);
      if (!p.gen->start(y).ok()) std::abort();
    }
  }

  void measure() {
    for (Part& p : parts) {
      KDL::JntArray qa(static_cast<unsigned>(p.arm_q.size()));
      for (std::size_t i = 0; i < p.arm_q.size(); ++i) qa(static_cast<unsigned>(i)) = q[p.arm_q[i]];
      p.arm_fk->JntToCart(qa, p.gripper);
      p.gripper = p.world_T_robot * p.gripper;
      KDL::JntArray qc(1);
      qc(0) = p.q_drawer;
      p.cup_fk->JntToCart(qc, p.handle);
      p.handle = p.world_T_cupboard * p.handle;
      for (Vkc* v : {&p.pull, &p.open}) {
        const KDL::Frame o1 = v == &p.pull ? p.handle : p.world_T_cupboard;
        if (closed_form) {
          if (v == &p.pull) {
            cylindrical_closed_form(o1.Inverse() * p.gripper, v->chi);
          } else {
            cartesian_closed_form(o1.Inverse() * p.gripper, v->chi);
          }
          continue;
        }
        KDL::JntArray out(6);
        v->ik->CartToJnt(v->chi, o1.Inverse() * p.gripper, out);
        v->chi = out;
      }
    }
  }

  // One cycle; returns the joint velocities sent.
  Eigen::VectorXd cycle(double dt) {
    measure();
    const int np = static_cast<int>(parts.size());
    Eigen::MatrixXd A1(6 * np, n);
    Eigen::VectorXd ydot1(6 * np);
    for (int r = 0; r < np; ++r) {
      Part& p = parts[static_cast<std::size_t>(r)];
      // Robot Jacobian of the gripper (about its origin; the robot is only translated in the
      // world, so the base frame's Jacobian is the world's), in the stacked columns.
      KDL::JntArray qa(static_cast<unsigned>(p.arm_q.size()));
      for (std::size_t i = 0; i < p.arm_q.size(); ++i) qa(static_cast<unsigned>(i)) = q[p.arm_q[i]];
      KDL::Jacobian Ja(static_cast<unsigned>(p.arm_q.size()));
      p.arm_jac->JntToJac(qa, Ja);
      Eigen::MatrixXd J2 = Eigen::MatrixXd::Zero(6, n);
      for (std::size_t i = 0; i < p.arm_q.size(); ++i)
        J2.col(p.arm_q[i]) = Ja.data.col(static_cast<int>(i));
      Eigen::MatrixXd J1 = Eigen::MatrixXd::Zero(6, n);  // the handle does not move with q
      // J_f of the VKC in world coordinates, H its thresholded pseudo-inverse.
      KDL::Jacobian Jf(6);
      p.pull.jac->JntToJac(p.pull.chi, Jf);
      const Eigen::Isometry3d T1 = to_eigen(p.handle);
      Eigen::MatrixXd Jfw(6, 6);
      Jfw.topRows(3) = T1.linear() * Jf.data.topRows(3);
      Jfw.bottomRows(3) = T1.linear() * Jf.data.bottomRows(3);
      const Eigen::MatrixXd H = pinv(Jfw, 1e-6);
      A1.middleRows(6 * r, 6) = H * (J2 - J1);
      // Controller.
      Eigen::VectorXd y = p.pull.chi.data, yd(6), ff(6);
      for (int i = 0; i < 6; ++i) {
        yd[i] = p.gen->position()[i];
        ff[i] = p.gen->velocity()[i];
      }
      ydot1.segment(6 * r, 6) = ff + 2.0 * (yd - y);
    }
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
    std::vector<L> levels{{A1 * s.asDiagonal(), ydot1, Eigen::VectorXd::Ones(6 * np)},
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
    for (Part& p : parts)
      (void)p.gen->step(dt);  // the engine's generator, its status checked there
    return qdot;
  }
};

void CycleBaseline(benchmark::State& state, Baseline& b, Deployed& d) {
  b.restart();
  {
    // Both compute the same cycle: from the same state, the same joint velocities.
    d.restart();
    (void)d.cycle();
    const Eigen::VectorXd qdot = b.cycle(0.001);
    double diff = 0.0;
    for (int i = 0; i < b.n; ++i) diff = std::max(diff, std::abs(qdot[i] - d.engine->qdot()[i]));
    state.counters["qdot_diff"] = diff;
    if (diff > 1e-6) {
      if (std::getenv("ITASC_BENCH_DEBUG"))
        for (int i = 0; i < b.n; ++i)
          std::fprintf(stderr, "%d %s q %.6f base %.9f engine %.9f\n", i,
                       d.engine->joint_names()[i].c_str(), b.q[i], qdot[i], d.engine->qdot()[i]);
      state.SkipWithError("the baseline does not compute the engine's cycle");
    }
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
void DrawerCycleBaseline(benchmark::State& state, bool closed_form) {
  CycleBaseline(state, Baseline::get(closed_form), Deployed::get());
}
BENCHMARK_CAPTURE(DrawerCycleBaseline, lma, false)->Name("DrawerCycle/baseline");
BENCHMARK_CAPTURE(DrawerCycleBaseline, closed_form, true)->Name("DrawerCycle/baseline_closed_form");

// Two PR2s and two drawers (34 joints, bench/synthetic.hpp): the same cycle for both robots.
void TwoDrawersItasc(benchmark::State& state) { CycleItasc(state, Deployed::two()); }
void TwoDrawersBaseline(benchmark::State& state, bool closed_form) {
  CycleBaseline(state, Baseline::two(closed_form), Deployed::two());
}
BENCHMARK(TwoDrawersItasc)->Name("TwoDrawersCycle/itasc");
BENCHMARK_CAPTURE(TwoDrawersBaseline, lma, false)->Name("TwoDrawersCycle/baseline");
BENCHMARK_CAPTURE(TwoDrawersBaseline, closed_form, true)
    ->Name("TwoDrawersCycle/baseline_closed_form");

}  // namespace
