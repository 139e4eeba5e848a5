// Forward kinematics and Jacobians. The hot loops work on the KinematicModel's folded layout (one step per
// moving joint, fixed joints merged into origins) with plain 3x3 / 3-vector arithmetic.
#include <algorithm>
#include <cmath>

#include "itasc/kinematics/model.hpp"

namespace itasc::kinematics {

std::string_view joint_type_name(JointType t) {
  switch (t) {
    case JointType::Fixed: return "fixed";
    case JointType::Revolute: return "revolute";
    case JointType::Continuous: return "continuous";
    case JointType::Prismatic: return "prismatic";
  }
  return "?";
}

std::optional<int> KinematicModel::frame_index(std::string_view link_name) const {
  for (std::size_t i = 0; i < links_.size(); ++i)
    if (links_[i].name == link_name) return static_cast<int>(i);
  return std::nullopt;
}

std::optional<int> KinematicModel::joint_index(std::string_view joint_name) const {
  for (std::size_t i = 0; i < joints_.size(); ++i)
    if (joints_[i].name == joint_name) return static_cast<int>(i);
  return std::nullopt;
}

std::vector<std::string> KinematicModel::frame_names() const {
  std::vector<std::string> out;
  out.reserve(links_.size());
  for (const Link& l : links_) out.push_back(l.name);
  return out;
}

std::vector<std::string> KinematicModel::q_names() const {
  std::vector<std::string> out;
  out.reserve(q_joint_.size());
  for (int j : q_joint_) out.push_back(joints_[j].name);
  return out;
}

std::vector<int> KinematicModel::frame_support(int frame) const {
  std::vector<int> out;
  for (int v = frame_motion(frame); v >= 0; v = motions_[static_cast<std::size_t>(v)].parent) {
    out.push_back(v);
  }
  std::reverse(out.begin(), out.end());
  return out;
}

Data::Data(const KinematicModel& model)
    : frame_pose(static_cast<std::size_t>(model.num_frames()), Eigen::Isometry3d::Identity()),
      joint_R(static_cast<std::size_t>(model.nq()), Eigen::Matrix3d::Identity()),
      joint_p(static_cast<std::size_t>(model.nq()), Eigen::Vector3d::Zero()),
      path(static_cast<std::size_t>(model.nq()), -1) {}

std::string describe(const Result& r) {
  switch (r.status) {
    case Status::Ok: return "ok";
    case Status::WrongSize:
      return "wrong size: expected " + std::to_string(r.expected) + ", got " + std::to_string(r.got);
    case Status::UnknownFrame:
      return "frame index " + std::to_string(r.got) + " out of range (the model has " +
             std::to_string(r.expected) + " frames)";
    case Status::NotFinite: return "q[" + std::to_string(r.got) + "] is not finite";
  }
  return "?";
}

namespace {

// R * rotation(axis, angle), specialised for the coordinate axes most URDFs use.
inline void rotate_about(Eigen::Matrix3d& R, const KinematicModel::Motion& m, double angle) {
  using K = KinematicModel::AxisKind;
  double a = angle;
  switch (m.kind) {
    case K::NegX:
    case K::NegY:
    case K::NegZ: a = -angle; break;
    default: break;
  }
  const double s = std::sin(a);
  const double c = std::cos(a);
  switch (m.kind) {
    case K::PosX:
    case K::NegX: {
      const Eigen::Vector3d c1 = R.col(1);
      const Eigen::Vector3d c2 = R.col(2);
      R.col(1) = c * c1 + s * c2;
      R.col(2) = c * c2 - s * c1;
      return;
    }
    case K::PosY:
    case K::NegY: {
      const Eigen::Vector3d c0 = R.col(0);
      const Eigen::Vector3d c2 = R.col(2);
      R.col(0) = c * c0 - s * c2;
      R.col(2) = s * c0 + c * c2;
      return;
    }
    case K::PosZ:
    case K::NegZ: {
      const Eigen::Vector3d c0 = R.col(0);
      const Eigen::Vector3d c1 = R.col(1);
      R.col(0) = c * c0 + s * c1;
      R.col(1) = c * c1 - s * c0;
      return;
    }
    case K::General: {
      // Rodrigues: rot = c I + s [a]x + (1 - c) a a^T
      const Eigen::Vector3d& u = m.axis;
      Eigen::Matrix3d rot;
      const double t = 1.0 - c;
      rot << c + t * u.x() * u.x(), t * u.x() * u.y() - s * u.z(), t * u.x() * u.z() + s * u.y(),
          t * u.x() * u.y() + s * u.z(), c + t * u.y() * u.y(), t * u.y() * u.z() - s * u.x(),
          t * u.x() * u.z() - s * u.y(), t * u.y() * u.z() + s * u.x(), c + t * u.z() * u.z();
      R = (R * rot).eval();
      return;
    }
  }
}

inline Eigen::Vector3d world_axis(const KinematicModel::Motion& m, const Eigen::Matrix3d& R);

// World pose of moving joint v's frame, given its parent's world pose.
inline void joint_pose(const KinematicModel::Motion& m, const Eigen::Matrix3d& PR, const Eigen::Vector3d& Pp,
                       double q, Eigen::Matrix3d& R, Eigen::Vector3d& p) {
  if (m.pure_translation) {
    R = PR;
  } else {
    R.noalias() = PR * m.R;
  }
  p.noalias() = PR * m.p;
  p += Pp;
  if (m.prismatic) {
    p.noalias() += world_axis(m, R) * q;
  } else {
    rotate_about(R, m, q);
  }
}

inline bool all_finite(const Eigen::Ref<const Eigen::VectorXd>& q, int& bad) {
  for (Eigen::Index i = 0; i < q.size(); ++i) {
    if (!std::isfinite(q[i])) {
      bad = static_cast<int>(i);
      return false;
    }
  }
  return true;
}

// The joint axis in world coordinates.
inline Eigen::Vector3d world_axis(const KinematicModel::Motion& m, const Eigen::Matrix3d& R) {
  using K = KinematicModel::AxisKind;
  switch (m.kind) {
    case K::PosX: return R.col(0);
    case K::NegX: return -R.col(0);
    case K::PosY: return R.col(1);
    case K::NegY: return -R.col(1);
    case K::PosZ: return R.col(2);
    case K::NegZ: return -R.col(2);
    case K::General: break;
  }
  return R * m.axis;
}

inline void fill_column(const KinematicModel::Motion& m, const Eigen::Matrix3d& R, const Eigen::Vector3d& p,
                        const Eigen::Vector3d& end,
                        Eigen::Ref<Eigen::Matrix<double, 6, Eigen::Dynamic>>& J, int col) {
  const Eigen::Vector3d z = world_axis(m, R);
  if (m.prismatic) {
    J.col(col).head<3>() = z;
    J.col(col).tail<3>().setZero();
  } else {
    J.col(col).head<3>() = z.cross(end - p);
    J.col(col).tail<3>() = z;
  }
}

}  // namespace

Result forward_kinematics(const KinematicModel& model, Data& data,
                          const Eigen::Ref<const Eigen::VectorXd>& q) noexcept {
  const int nq = model.nq();
  if (q.size() != nq) return {Status::WrongSize, nq, static_cast<int>(q.size())};
  int bad = 0;
  if (!all_finite(q, bad)) return {Status::NotFinite, 0, bad};
  const Eigen::Matrix3d RW = data.world_T_root.linear();
  const Eigen::Vector3d pW = data.world_T_root.translation();
  const auto& motions = model.motions();
  for (int v = 0; v < nq; ++v) {
    const KinematicModel::Motion& m = motions[static_cast<std::size_t>(v)];
    const bool root = m.parent < 0;
    const Eigen::Matrix3d& PR = root ? RW : data.joint_R[static_cast<std::size_t>(m.parent)];
    const Eigen::Vector3d& Pp = root ? pW : data.joint_p[static_cast<std::size_t>(m.parent)];
    joint_pose(m, PR, Pp, q[v], data.joint_R[static_cast<std::size_t>(v)],
               data.joint_p[static_cast<std::size_t>(v)]);
  }
  const auto& tails = model.tails();
  for (std::size_t l = 0; l < tails.size(); ++l) {
    const KinematicModel::Tail& t = tails[l];
    const bool root = t.motion < 0;
    const Eigen::Matrix3d& PR = root ? RW : data.joint_R[static_cast<std::size_t>(t.motion)];
    const Eigen::Vector3d& Pp = root ? pW : data.joint_p[static_cast<std::size_t>(t.motion)];
    Eigen::Isometry3d& out = data.frame_pose[l];
    if (t.identity) {
      out.linear() = PR;
      out.translation() = Pp;
    } else {
      out.linear().noalias() = PR * t.R;
      out.translation().noalias() = PR * t.p;
      out.translation() += Pp;
    }
  }
  return {};
}

Result frame_jacobian(const KinematicModel& model, const Data& data, int frame,
                      Eigen::Ref<Eigen::Matrix<double, 6, Eigen::Dynamic>> J) noexcept {
  if (frame < 0 || frame >= model.num_frames()) return {Status::UnknownFrame, model.num_frames(), frame};
  if (J.cols() != model.nq()) return {Status::WrongSize, model.nq(), static_cast<int>(J.cols())};
  J.setZero();
  const Eigen::Vector3d end = data.frame_pose[static_cast<std::size_t>(frame)].translation();
  const auto& motions = model.motions();
  for (int v = model.frame_motion(frame); v >= 0; v = motions[static_cast<std::size_t>(v)].parent) {
    const auto i = static_cast<std::size_t>(v);
    fill_column(motions[i], data.joint_R[i], data.joint_p[i], end, J, v);
  }
  return {};
}

Result frame_pose_jacobian(const KinematicModel& model, Data& data,
                           const Eigen::Ref<const Eigen::VectorXd>& q, int frame,
                           Eigen::Isometry3d& world_T_frame,
                           Eigen::Ref<Eigen::Matrix<double, 6, Eigen::Dynamic>> J) noexcept {
  const int nq = model.nq();
  if (frame < 0 || frame >= model.num_frames()) return {Status::UnknownFrame, model.num_frames(), frame};
  if (q.size() != nq) return {Status::WrongSize, nq, static_cast<int>(q.size())};
  if (J.cols() != nq) return {Status::WrongSize, nq, static_cast<int>(J.cols())};
  if (data.path.size() != static_cast<std::size_t>(nq)) {
    return {Status::WrongSize, nq, static_cast<int>(data.path.size())};  // Data of another model
  }
  const auto& motions = model.motions();
  // The support, leaf first, into the preallocated scratch (a path has at most nq joints).
  std::size_t depth = 0;
  for (int v = model.frame_motion(frame); v >= 0; v = motions[static_cast<std::size_t>(v)].parent) {
    if (!std::isfinite(q[v])) return {Status::NotFinite, 0, v};
    data.path[depth++] = v;
  }
  const std::span<const int> support(data.path.data(), depth);
  const Eigen::Matrix3d RW = data.world_T_root.linear();
  const Eigen::Vector3d pW = data.world_T_root.translation();
  // From the root outwards every joint's parent is the previous one.
  const Eigen::Matrix3d* PR = &RW;
  const Eigen::Vector3d* Pp = &pW;
  for (auto it = support.rbegin(); it != support.rend(); ++it) {
    const int v = *it;
    const auto i = static_cast<std::size_t>(v);
    joint_pose(motions[i], *PR, *Pp, q[v], data.joint_R[i], data.joint_p[i]);
    PR = &data.joint_R[i];
    Pp = &data.joint_p[i];
  }
  const KinematicModel::Tail& t = model.tails()[static_cast<std::size_t>(frame)];
  if (t.identity) {
    world_T_frame.linear() = *PR;
    world_T_frame.translation() = *Pp;
  } else {
    world_T_frame.linear().noalias() = *PR * t.R;
    world_T_frame.translation().noalias() = *PR * t.p;
    world_T_frame.translation() += *Pp;
  }
  world_T_frame.makeAffine();
  J.setZero();
  const Eigen::Vector3d end = world_T_frame.translation();
  for (int v : support) {
    const auto i = static_cast<std::size_t>(v);
    fill_column(motions[i], data.joint_R[i], data.joint_p[i], end, J, v);
  }
  return {};
}

void change_reference_point(Eigen::Ref<Eigen::Matrix<double, 6, Eigen::Dynamic>> J,
                            const Eigen::Vector3d& from, const Eigen::Vector3d& to) noexcept {
  const Eigen::Vector3d r = to - from;
  for (Eigen::Index c = 0; c < J.cols(); ++c) {
    const Eigen::Vector3d w = J.col(c).tail<3>();
    J.col(c).head<3>() += w.cross(r);
  }
}

}  // namespace itasc::kinematics
