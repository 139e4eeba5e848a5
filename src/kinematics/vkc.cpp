// Virtual kinematic chains. All evaluation works on fixed-maximum-size Eigen types (at most
// kMaxVkcDof columns), so nothing touches the heap in the control loop.
#include "itasc/kinematics/vkc.hpp"

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <random>

#include "itasc/core/suggest.hpp"

namespace itasc::kinematics {

namespace {

using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxVkcDof, 1>;
using Jac = Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::ColMajor, 6, kMaxVkcDof>;
using Sq = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxVkcDof,
                         kMaxVkcDof>;
using Vector6 = Eigen::Matrix<double, 6, 1>;

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;

constexpr std::string_view kNames[] = {"TransX", "TransY", "TransZ", "RotX", "RotY", "RotZ"};

inline int axis_of(Primitive p) { return static_cast<int>(p) % 3; }
inline bool is_rot(Primitive p) { return static_cast<int>(p) >= 3; }

inline Eigen::Matrix3d rot(int axis, double a) {
  const double s = std::sin(a);
  const double c = std::cos(a);
  Eigen::Matrix3d R;
  switch (axis) {
    case 0: R << 1, 0, 0, 0, c, -s, 0, s, c; break;
    case 1: R << c, 0, s, 0, 1, 0, -s, 0, c; break;
    default: R << c, -s, 0, s, c, 0, 0, 0, 1; break;
  }
  return R;
}

// Angle of a pure rotation about coordinate axis `axis`.
inline double angle_about(int axis, const Eigen::Matrix3d& M) {
  const int i = (axis + 1) % 3;
  const int j = (axis + 2) % 3;
  return std::atan2(M(j, i), M(i, i));
}

inline double unwrap_near(double x, double hint) {
  return x + kTwoPi * std::round((hint - x) / kTwoPi);
}

inline Eigen::Vector3d rotation_log(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

template <typename ChiT>
void chain_forward(std::span<const Primitive> chain, const ChiT& chi, Eigen::Matrix3d& R,
                   Eigen::Vector3d& p) {
  R.setIdentity();
  p.setZero();
  for (std::size_t i = 0; i < chain.size(); ++i) {
    const int a = axis_of(chain[i]);
    if (is_rot(chain[i])) {
      R = (R * rot(a, chi[static_cast<Eigen::Index>(i)])).eval();
    } else {
      p += R.col(a) * chi[static_cast<Eigen::Index>(i)];
    }
  }
}

template <typename ChiT, typename JacT>
void chain_jacobian(std::span<const Primitive> chain, const ChiT& chi, Eigen::Matrix3d& R,
                    Eigen::Vector3d& p, JacT& J) {
  std::array<Eigen::Vector3d, kMaxVkcDof> z;
  std::array<Eigen::Vector3d, kMaxVkcDof> o;
  R.setIdentity();
  p.setZero();
  for (std::size_t i = 0; i < chain.size(); ++i) {
    const int a = axis_of(chain[i]);
    z[i] = R.col(a);
    o[i] = p;
    if (is_rot(chain[i])) {
      R = (R * rot(a, chi[static_cast<Eigen::Index>(i)])).eval();
    } else {
      p += R.col(a) * chi[static_cast<Eigen::Index>(i)];
    }
  }
  for (std::size_t i = 0; i < chain.size(); ++i) {
    const auto c = static_cast<Eigen::Index>(i);
    if (is_rot(chain[i])) {
      J.col(c).template head<3>() = z[i].cross(p - o[i]);
      J.col(c).template tail<3>() = z[i];
    } else {
      J.col(c).template head<3>() = z[i];
      J.col(c).template tail<3>().setZero();
    }
  }
}

// Both Euler-angle solutions of R = R_a(x) R_b(y) R_c(z) (a != b, b != c), angles unwrapped
// next to the hint; in gimbal lock x keeps the hint's value and there is one solution.
int euler_solutions(int a, int b, int c, const Eigen::Matrix3d& R, const double* hint,
                    double out[2][3]) {
  const Eigen::Vector3d e = R.eulerAngles(a, b, c);
  const bool proper = a == c;
  const double y = e[1];
  const bool lock = proper ? std::abs(std::sin(y)) < 1e-9 : std::abs(std::cos(y)) < 1e-9;
  auto finish = [&](double x, double yy, int k) {
    const double xu = unwrap_near(x, hint[0]);
    const double yu = unwrap_near(yy, hint[1]);
    const Eigen::Matrix3d M = (rot(a, xu) * rot(b, yu)).transpose() * R;
    out[k][0] = xu;
    out[k][1] = yu;
    out[k][2] = unwrap_near(angle_about(c, M), hint[2]);
  };
  if (lock) {
    finish(hint[0], y, 0);
    return 1;
  }
  finish(e[0], y, 0);
  finish(e[0] + kPi, proper ? -y : kPi - y, 1);
  return 2;
}

}  // namespace

std::string_view primitive_name(Primitive p) { return kNames[static_cast<int>(p)]; }

std::optional<Primitive> parse_primitive(std::string_view name) {
  for (int i = 0; i < 6; ++i)
    if (kNames[i] == name) return static_cast<Primitive>(i);
  return std::nullopt;
}

std::string_view vkc_status_name(VkcStatus s) {
  switch (s) {
    case VkcStatus::Ok: return "ok";
    case VkcStatus::WrongSize: return "wrong size";
    case VkcStatus::NotFinite: return "not finite";
    case VkcStatus::Unreachable: return "unreachable";
    case VkcStatus::NotConverged: return "not converged";
  }
  return "?";
}

std::optional<Vkc> Vkc::create(std::span<const Primitive> chain) {
  if (chain.empty() || chain.size() > static_cast<std::size_t>(kMaxVkcDof)) return std::nullopt;
  Vkc v;
  v.n_ = static_cast<int>(chain.size());
  std::copy(chain.begin(), chain.end(), v.chain_.begin());
  if (v.n_ == 6 && is_rot(chain[3]) && is_rot(chain[4]) && is_rot(chain[5]) &&
      axis_of(chain[3]) != axis_of(chain[4]) && axis_of(chain[4]) != axis_of(chain[5])) {
    const int a0 = axis_of(chain[0]), a1 = axis_of(chain[1]), a2 = axis_of(chain[2]);
    if (!is_rot(chain[0]) && !is_rot(chain[1]) && !is_rot(chain[2]) && a0 != a1 && a1 != a2 &&
        a0 != a2) {
      v.closed_ = Closed::Cartesian;
    } else if (!is_rot(chain[0]) && is_rot(chain[1]) && !is_rot(chain[2]) && a0 == a1 &&
               a2 != a0) {
      v.closed_ = Closed::Cylindrical;
    }
  }
  return v;
}

VkcStatus Vkc::forward(const Eigen::Ref<const Eigen::VectorXd>& chi,
                       Eigen::Isometry3d& T) const noexcept {
  if (chi.size() != n_) return VkcStatus::WrongSize;
  Eigen::Matrix3d R;
  Eigen::Vector3d p;
  chain_forward(chain(), chi, R, p);
  T.linear() = R;
  T.translation() = p;
  T.makeAffine();
  return VkcStatus::Ok;
}

VkcStatus Vkc::jacobian(const Eigen::Ref<const Eigen::VectorXd>& chi,
                        Eigen::Ref<Eigen::Matrix<double, 6, Eigen::Dynamic>> J) const noexcept {
  Eigen::Isometry3d T;
  return forward_jacobian(chi, T, J);
}

VkcStatus Vkc::forward_jacobian(const Eigen::Ref<const Eigen::VectorXd>& chi, Eigen::Isometry3d& T,
                                Eigen::Ref<Eigen::Matrix<double, 6, Eigen::Dynamic>> J) const noexcept {
  if (chi.size() != n_ || J.cols() != n_) return VkcStatus::WrongSize;
  Eigen::Matrix3d R;
  Eigen::Vector3d p;
  chain_jacobian(chain(), chi, R, p, J);
  T.linear() = R;
  T.translation() = p;
  T.makeAffine();
  return VkcStatus::Ok;
}

VkcIkResult Vkc::inverse(const Eigen::Isometry3d& T, Eigen::Ref<Eigen::VectorXd> chi) const noexcept {
  if (chi.size() != n_) return {VkcStatus::WrongSize, 0, 0.0, 0.0};
  if (!chi.allFinite() || !T.matrix().allFinite()) return {VkcStatus::NotFinite, 0, 0.0, 0.0};
  if (closed_ != Closed::None) {
    const VkcIkResult r = inverse_closed(T, chi);
    if (r.ok()) return r;
  }
  return inverse_newton(T, chi);
}

VkcIkResult Vkc::inverse_closed(const Eigen::Isometry3d& T,
                                Eigen::Ref<Eigen::VectorXd> chi) const noexcept {
  const Eigen::Matrix3d R = T.linear();
  const Eigen::Vector3d p = T.translation();
  const int ea = axis_of(chain_[3]), eb = axis_of(chain_[4]), ec = axis_of(chain_[5]);
  const double hint_euler[3] = {chi[3], chi[4], chi[5]};
  double best[6] = {0, 0, 0, 0, 0, 0};
  double best_dist = std::numeric_limits<double>::infinity();
  auto consider = [&](const double head[3], const Eigen::Matrix3d& Re) {
    double eul[2][3];
    const int ns = euler_solutions(ea, eb, ec, Re, hint_euler, eul);
    for (int k = 0; k < ns; ++k) {
      const double cand[6] = {head[0], head[1], head[2], eul[k][0], eul[k][1], eul[k][2]};
      double d = 0.0;
      for (int i = 0; i < 6; ++i) d += (cand[i] - chi[i]) * (cand[i] - chi[i]);
      if (d < best_dist) {
        best_dist = d;
        std::copy(cand, cand + 6, best);
      }
    }
  };
  double position_tolerance = 1e-9;
  if (closed_ == Closed::Cartesian) {
    const double head[3] = {p[axis_of(chain_[0])], p[axis_of(chain_[1])], p[axis_of(chain_[2])]};
    consider(head, R);
  } else {
    const int k = axis_of(chain_[0]);
    const int m = axis_of(chain_[2]);
    const int n = 3 - k - m;
    // e_k x e_m = s e_n
    const double s = ((k + 1) % 3 == m) ? 1.0 : -1.0;
    const double x = p[m];
    const double y = s * p[n];
    const double rho = std::hypot(x, y);
    if (rho < kVkcAxisBlendRadius) {
      // Near the axis the angle is ill-determined: the exact one swings by up to pi for a
      // sub-micrometre motion. Within kVkcAxisHoldRadius keep the hint's angle; out to
      // kVkcAxisBlendRadius move it smoothly from there to the exact angle of the nearest branch.
      // The radius is the signed offset along the angle taken; the offset perpendicular to it
      // (at most rho) is the residual, reported in position_error.
      const double exact = std::remainder(std::atan2(y, x) - chi[1], kPi);  // nearest branch
      const double u = std::clamp((rho - kVkcAxisHoldRadius) /
                                      (kVkcAxisBlendRadius - kVkcAxisHoldRadius),
                                  0.0, 1.0);
      const double th = chi[1] + u * u * (3.0 - 2.0 * u) * exact;
      const double head[3] = {p[k], th, x * std::cos(th) + y * std::sin(th)};
      consider(head, rot(k, th).transpose() * R);
      position_tolerance = std::max(position_tolerance, rho + 1e-9);
    } else {
      const double th = std::atan2(y, x);
      for (int branch = 0; branch < 2; ++branch) {
        const double t = unwrap_near(branch == 0 ? th : th + kPi, chi[1]);
        const double head[3] = {p[k], t, branch == 0 ? rho : -rho};
        consider(head, rot(k, t).transpose() * R);
      }
    }
  }
  Eigen::Matrix3d Rc;
  Eigen::Vector3d pc;
  chain_forward(chain(), best, Rc, pc);
  VkcIkResult r;
  r.position_error = (pc - p).norm();
  r.rotation_error = rotation_log(Rc.transpose() * R).norm();
  if (r.position_error > position_tolerance || r.rotation_error > 1e-9) {
    r.status = VkcStatus::NotConverged;
    return r;
  }
  for (int i = 0; i < 6; ++i) chi[i] = best[i];
  return r;
}

VkcIkResult Vkc::inverse_newton(const Eigen::Isometry3d& T,
                                Eigen::Ref<Eigen::VectorXd> chi) const noexcept {
  if (chi.size() != n_) return {VkcStatus::WrongSize, 0, 0.0, 0.0};
  if (!chi.allFinite() || !T.matrix().allFinite()) return {VkcStatus::NotFinite, 0, 0.0, 0.0};
  const Eigen::Matrix3d Rt = T.linear();
  const Eigen::Vector3d pt = T.translation();
  const auto ch = chain();
  Vec x = chi;
  Vec trial(n_);
  Jac J(6, n_);
  Sq A(n_, n_);
  Vec g(n_);
  Vec step(n_);
  Eigen::Matrix3d R;
  Eigen::Vector3d p;
  auto residual = [&](const Vec& v, Vector6& e) {
    chain_forward(ch, v, R, p);
    e.head<3>() = pt - p;
    e.tail<3>() = rotation_log(Rt * R.transpose());
  };
  Vector6 e;
  residual(x, e);
  double err2 = e.squaredNorm();
  double lambda = 1e-6;
  VkcIkResult r;
  bool stationary = false;
  constexpr int kMaxIterations = 100;
  int it = 0;
  for (; it < kMaxIterations && err2 > 1e-26; ++it) {
    chain_jacobian(ch, x, R, p, J);
    g.noalias() = J.transpose() * e;
    if (g.norm() < 1e-15) {
      stationary = true;
      break;
    }
    bool improved = false;
    while (lambda < 1e10) {
      A.noalias() = J.transpose() * J;
      A.diagonal().array() += lambda;
      step = A.ldlt().solve(g);
      trial = x + step;
      Vector6 et;
      residual(trial, et);
      const double e2 = et.squaredNorm();
      if (e2 < err2) {
        x = trial;
        e = et;
        err2 = e2;
        lambda = std::max(lambda * 0.1, 1e-12);
        improved = true;
        break;
      }
      lambda *= 10.0;
    }
    if (!improved) {
      stationary = true;
      break;
    }
  }
  residual(x, e);
  r.iterations = it;
  r.position_error = e.head<3>().norm();
  r.rotation_error = e.tail<3>().norm();
  chi = x;
  if (r.position_error <= 1e-9 && r.rotation_error <= 1e-9) {
    r.status = VkcStatus::Ok;
  } else if (stationary || n_ < 6) {
    r.status = VkcStatus::Unreachable;
  } else {
    r.status = VkcStatus::NotConverged;
  }
  return r;
}

int vkc_generic_rank(std::span<const Primitive> chain) {
  if (chain.empty()) return 0;
  std::mt19937 rng(20130603u);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  std::uniform_real_distribution<double> length(0.2, 1.0);
  int best = 0;
  Eigen::MatrixXd J(6, static_cast<Eigen::Index>(chain.size()));
  Eigen::VectorXd chi(static_cast<Eigen::Index>(chain.size()));
  for (int sample = 0; sample < 4; ++sample) {
    for (std::size_t i = 0; i < chain.size(); ++i)
      chi[static_cast<Eigen::Index>(i)] = is_rot(chain[i]) ? angle(rng) : length(rng);
    Eigen::Matrix3d R;
    Eigen::Vector3d p;
    chain_jacobian(chain, chi, R, p, J);
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J);
    const auto& sv = svd.singularValues();
    const double tol = 1e-9 * std::max(1.0, sv.size() ? sv[0] : 0.0);
    int rank = 0;
    for (Eigen::Index i = 0; i < sv.size(); ++i)
      if (sv[i] > tol) ++rank;
    best = std::max(best, rank);
  }
  return best;
}

std::vector<ChainProblem> check_vkc_chain(std::span<const std::string> segments) {
  std::vector<ChainProblem> out;
  std::vector<Primitive> chain;
  std::vector<std::string> names(std::begin(kNames), std::end(kNames));
  bool unknown = false;
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const auto p = parse_primitive(segments[i]);
    if (!p) {
      const int idx = static_cast<int>(i) + 1;
      out.push_back({"unknown chain segment '" + segments[i] +
                         "' (valid: TransX, TransY, TransZ, RotX, RotY, RotZ)",
                     did_you_mean(segments[i], names), idx, idx});
      unknown = true;
      continue;
    }
    chain.push_back(*p);
  }
  if (unknown) return out;
  bool identical = false;
  for (std::size_t i = 0; i + 1 < chain.size();) {
    std::size_t j = i;
    while (j + 1 < chain.size() && chain[j + 1] == chain[i]) ++j;
    if (j > i) {
      const int a = static_cast<int>(i) + 1;
      const int b = static_cast<int>(j) + 1;
      out.push_back({"identical consecutive chain segments (" + std::to_string(a) + "-" +
                         std::to_string(b) + ")",
                     "the second " + segments[i] + " adds no motion: remove it", a, b});
      identical = true;
    }
    i = j + 1;
  }
  if (chain.size() > static_cast<std::size_t>(kMaxVkcDof)) {
    out.push_back({"chain has " + std::to_string(chain.size()) + " segments; at most " +
                       std::to_string(kMaxVkcDof) + " are supported",
                   "", 0, 0});
    return out;
  }
  if (identical) return out;  // the rank deficit follows from the duplicate
  const int rank = vkc_generic_rank(chain);
  if (rank < 6) {
    std::string text;
    for (const auto& s : segments) text += (text.empty() ? "" : " ") + s;
    if (text.empty()) text = "(empty)";
    out.push_back({"chain spans only a " + std::to_string(rank) +
                       "-D relative motion (needs 6): " + text,
                   "o2 must be able to move in 3 translations and 3 rotations relative to o1, "
                   "e.g. TransX TransY TransZ RotX RotY RotZ",
                   0, 0});
  }
  return out;
}

}  // namespace itasc::kinematics
