// Virtual kinematic chains (docs/design.md, Execution): a chain of 1-DOF primitives from frame o1 to
// frame o2 whose joint values are the task's feature coordinates chi_f.
//
// Each primitive moves the frame built so far along (Trans*) or about (Rot*) one of its own
// axes, so T_o1_o2(chi) = P_1(chi_1) * P_2(chi_2) * ... * P_n(chi_n).
//
// J_f convention: 6 x n_f; column i is the twist of o2 relative to o1 when chi_i moves at unit
// speed. Rows 0-2: velocity of o2's origin, rows 3-5: angular velocity, both in o1 coordinates.
// To express it in the world (as the robots' Jacobians are), multiply both 3-row blocks by
// world_R_o1; the reference point stays o2's origin:
//   J_f_world = blockdiag(world_R_o1, world_R_o1) * J_f.
// Then the loop closure reads J(o1) qdot + J_f_world chidot = J(o2) qdot with J(o1) and J(o2)
// both taken about o2's origin (see change_reference_point in model.hpp).
//
// Evaluation (forward, jacobian, inverse) allocates nothing.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace itasc::kinematics {

enum class Primitive : std::uint8_t { TransX, TransY, TransZ, RotX, RotY, RotZ };

std::string_view primitive_name(Primitive p);  // "TransX", ...
std::optional<Primitive> parse_primitive(std::string_view name);

constexpr int kMaxVkcDof = 12;

// The cylindrical chain's angle about its axis is ill-determined close to the axis (its exact
// value swings by up to pi while o2 moves a fraction of a micrometre past it). Within
// kVkcAxisHoldRadius of the axis inverse() keeps the previous angle; between it and
// kVkcAxisBlendRadius it moves smoothly to the exact one. The price: a position residual, the
// offset perpendicular to the angle kept, below the distance from the axis (position_error).
inline constexpr double kVkcAxisHoldRadius = 5e-5;   // m
inline constexpr double kVkcAxisBlendRadius = 1e-4;  // m

enum class [[nodiscard]] VkcStatus : std::uint8_t {
  Ok,
  WrongSize,     // chi or J does not have dof() entries / columns
  NotFinite,     // the hint or the pose holds a NaN or an infinity
  Unreachable,   // the chain cannot reach T exactly (fewer than 6 DOF); chi is the closest fit
  NotConverged,  // the iteration limit was hit; chi is the best found
};

std::string_view vkc_status_name(VkcStatus s);

struct [[nodiscard]] VkcIkResult {
  VkcStatus status = VkcStatus::Ok;
  int iterations = 0;       // 0 for the closed form
  double position_error = 0.0;  // |p(chi) - p(T)| in metres
  double rotation_error = 0.0;  // angle of R(chi)^T R(T) in radians
  bool ok() const { return status == VkcStatus::Ok; }
};

class Vkc {
 public:
  // 1 to kMaxVkcDof primitives; nullopt otherwise (check_vkc_chain says why, for users).
  static std::optional<Vkc> create(std::span<const Primitive> chain);

  int dof() const { return n_; }
  std::span<const Primitive> chain() const { return {chain_.data(), static_cast<std::size_t>(n_)}; }
  // True when inverse() uses a closed form: three translations along distinct axes, or the
  // cylindrical TransA RotA TransB (B != A), followed by three rotations forming Euler angles.
  // The paper's TransZ RotZ TransX RotX RotY RotZ is of the second kind.
  bool closed_form() const { return closed_ != Closed::None; }

  // T_o1_o2 for chi (dof() entries).
  VkcStatus forward(const Eigen::Ref<const Eigen::VectorXd>& chi,
                    Eigen::Isometry3d& T_o1_o2) const noexcept;
  // J_f (convention above); J must be 6 x dof().
  VkcStatus jacobian(const Eigen::Ref<const Eigen::VectorXd>& chi,
                     Eigen::Ref<Eigen::Matrix<double, 6, Eigen::Dynamic>> J) const noexcept;
  VkcStatus forward_jacobian(const Eigen::Ref<const Eigen::VectorXd>& chi, Eigen::Isometry3d& T_o1_o2,
                             Eigen::Ref<Eigen::Matrix<double, 6, Eigen::Dynamic>> J) const noexcept;

  // Inverse position kinematics: chi with T_o1_o2(chi) = T. On entry chi holds the previous
  // cycle's value (the hint); of the solutions, the one closest to it is returned, angles
  // unwrapped next to it, so that chi is continuous from one cycle to the next. At singular
  // poses the undetermined coordinates keep the hint's value: the Euler angles in gimbal lock,
  // and the cylinder's angle within kVkcAxisHoldRadius of its axis (blended to the exact angle
  // out to kVkcAxisBlendRadius; the perpendicular offset is then a residual, position_error).
  VkcIkResult inverse(const Eigen::Isometry3d& T_o1_o2, Eigen::Ref<Eigen::VectorXd> chi) const noexcept;

  // The damped Newton iteration from the hint, used for chains without a closed form (also
  // callable for any chain, e.g. to compare).
  VkcIkResult inverse_newton(const Eigen::Isometry3d& T_o1_o2,
                             Eigen::Ref<Eigen::VectorXd> chi) const noexcept;

 private:
  enum class Closed : std::uint8_t { None, Cartesian, Cylindrical };
  std::array<Primitive, kMaxVkcDof> chain_{};
  int n_ = 0;
  Closed closed_ = Closed::None;
  VkcIkResult inverse_closed(const Eigen::Isometry3d& T, Eigen::Ref<Eigen::VectorXd> chi) const noexcept;
};

// A problem found in a chain as a model writes it (primitive names), for verification.
struct ChainProblem {
  std::string message;  // e.g. "identical consecutive chain segments (1-2)"
  std::string help;     // "" or e.g. "did you mean 'RotZ'?"
  int first = 0;        // 1-based segment indices the problem concerns; 0 when the whole chain
  int last = 0;
};

// Unknown segment names, identical consecutive segments, chains longer than kMaxVkcDof, and
// chains that cannot span the 6-D relative motion between o1 and o2 (rank of J_f below 6 at
// generic configurations). Empty when the chain is fine.
std::vector<ChainProblem> check_vkc_chain(std::span<const std::string> segments);

// Rank of J_f at generic (seeded random) configurations, the largest found.
int vkc_generic_rank(std::span<const Primitive> chain);

}  // namespace itasc::kinematics
