// Frames a model adds to a URDF's links: a fixed offset from one link (with_fixed_frame).
#include <cmath>

#include "itasc/kinematics/model.hpp"

namespace itasc::kinematics {

std::optional<Model> with_fixed_frame(const Model& model, std::string name, int parent,
                                      const Eigen::Isometry3d& parent_T_frame) {
  if (parent < 0 || parent >= model.num_frames() || name.empty() ||
      model.frame_index(name).has_value() || !parent_T_frame.matrix().allFinite()) {
    return std::nullopt;
  }
  Model m = model;
  const int frame = m.num_frames();
  Joint j;
  // The offset as a fixed joint, named after the frame (URDF joints and links have separate
  // names; a joint of this name may exist, joint_index() then finds the URDF's first).
  j.name = name + "_frame_offset";
  j.type = JointType::Fixed;
  j.parent_link = parent;
  j.child_link = frame;
  j.origin = parent_T_frame;
  Link l;
  l.name = std::move(name);
  l.parent_joint = static_cast<int>(m.joints_.size());
  l.parent_link = parent;
  m.joints_.push_back(std::move(j));
  m.links_.push_back(std::move(l));
  // Relative to the nearest moving joint above the parent, as every link is: the parent's tail
  // followed by the offset.
  const Model::Tail& up = m.tails_[static_cast<std::size_t>(parent)];
  Model::Tail t;
  t.R = up.R * parent_T_frame.linear();
  t.p = up.R * parent_T_frame.translation() + up.p;
  t.motion = up.motion;
  t.identity = t.R == Eigen::Matrix3d::Identity() && t.p == Eigen::Vector3d::Zero();
  m.tails_.push_back(t);
  return m;
}

}  // namespace itasc::kinematics
