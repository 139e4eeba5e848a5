// Robot and object kinematics from URDF: an immutable Model (the tree of links and joints) and a
// preallocated Data (poses of one configuration), with the algorithms as free functions.
//
//   itasc::Diagnostics diags;
//   auto model = itasc::kinematics::load_urdf_file("robots/pr2.urdf", diags);
//   itasc::kinematics::Data data(*model);
//   data.world_T_root = scene_location;               // SceneElement.location of the robot
//   const int tool = *model->frame_index("r_gripper_tool_frame");
//   forward_kinematics(*model, data, q);              // every frame, allocation-free
//   const Eigen::Isometry3d& world_T_tool = frame_pose(data, tool);
//   frame_jacobian(*model, data, tool, J);            // J: 6 x nq
//
// Jacobian convention (the same as KDL's ChainJntToJacSolver with the chain base = the world):
// J is 6 x nq, column i belongs to q[i]. Rows 0-2 are the linear velocity of the frame's origin,
// rows 3-5 its angular velocity, both expressed in world coordinates:
//   [v_origin; omega] = J * qdot.
// Columns of joints that do not move the frame are zero. change_reference_point() gives the
// velocity of another point rigidly attached to the frame.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "itasc/core/diagnostic.hpp"

namespace itasc::kinematics {

enum class JointType : std::uint8_t { Fixed, Revolute, Continuous, Prismatic };

// "fixed", "revolute", "continuous", "prismatic" (the URDF spelling).
std::string_view joint_type_name(JointType t);

struct Joint {
  std::string name;
  JointType type = JointType::Fixed;
  int parent_link = -1;
  int child_link = -1;
  // Pose of the joint frame (= the child link frame at q = 0) in the parent link frame.
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
  // Unit axis in the joint frame (motion of the child relative to the parent for q > 0).
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  // Position limits; -inf/+inf for continuous joints, 0/0 for fixed ones.
  double lower = 0.0;
  double upper = 0.0;
  // Velocity limit; +inf when the URDF gives none.
  double velocity_limit = 0.0;
  // Index into q and column of the Jacobian; -1 for fixed joints.
  int q_index = -1;
  // A robot's joints are controlled (the solver drives them); an object's joints are not (they
  // move only because something pulls them, e.g. the drawer).
  bool controlled = false;
  int line = 0;  // line of the <joint> element in the URDF, 0 when unknown

  bool moves() const { return type != JointType::Fixed; }
};

struct Link {
  std::string name;
  int parent_joint = -1;  // -1 for the root
  int parent_link = -1;
  int line = 0;
};

class Model;

struct LoadOptions {
  // true for a Robot (joints controlled by the solver), false for an Object.
  bool controlled = true;
};

// The tree of one robot or object. Immutable after loading; copy it freely.
class Model {
 public:
  const std::string& name() const { return name_; }    // the <robot name="...">
  const std::string& source() const { return source_; }  // the file it came from
  // Number of moving joints = size of q = columns of a Jacobian.
  int nq() const { return static_cast<int>(q_joint_.size()); }
  int num_frames() const { return static_cast<int>(links_.size()); }

  // Links in depth-first order from the root (link 0); every link is a frame.
  std::span<const Link> links() const { return links_; }
  // Joints in depth-first order.
  std::span<const Joint> joints() const { return joints_; }
  // The joint that q[i] drives.
  const Joint& q_joint(int i) const { return joints_[q_joint_[i]]; }

  std::optional<int> frame_index(std::string_view link_name) const;
  std::optional<int> joint_index(std::string_view joint_name) const;
  std::vector<std::string> frame_names() const;
  std::vector<std::string> q_names() const;  // names of the moving joints, in q order

  // Limits per q entry.
  const Eigen::VectorXd& lower_limits() const { return lower_; }
  const Eigen::VectorXd& upper_limits() const { return upper_; }
  const Eigen::VectorXd& velocity_limits() const { return velocity_; }
  // The URDF's <initial_configuration> (an itasc extension other tools ignore); joints it does
  // not list are at 0, or at the nearest limit when 0 is outside their range.
  const Eigen::VectorXd& initial_configuration() const { return initial_; }
  bool controlled() const { return controlled_; }

  // The q indices that move `frame`, from the root outwards (allocates: for setup and reports;
  // the loop walks frame_motion() and Motion::parent instead).
  std::vector<int> frame_support(int frame) const;
  // The nearest moving joint at or above `frame` (its q index), -1 when no joint moves it. The
  // others follow through motions()[v].parent: the tree stores one parent per joint, never a
  // frame's whole ancestry, so memory stays linear in the depth (a 20 000-link chain is fine).
  int frame_motion(int frame) const {
    return frame < 0 || frame >= num_frames() ? -1 : tails_[static_cast<std::size_t>(frame)].motion;
  }

  // Internal layout, used by the algorithms (kept public for them, not for users).
  enum class AxisKind : std::uint8_t { PosX, NegX, PosY, NegY, PosZ, NegZ, General };
  struct Motion {  // one moving joint, with the fixed joints above it folded into its origin
    Eigen::Matrix3d R;  // pose of the joint frame at q = 0 in the frame of `parent`
    Eigen::Vector3d p;
    Eigen::Vector3d axis;
    int parent = -1;  // moving joint above, or -1 for the root
    AxisKind kind = AxisKind::General;
    bool prismatic = false;
    bool pure_translation = false;  // R is the identity (most URDF origins): skip a product
  };
  struct Tail {  // a link relative to the nearest moving joint above it
    Eigen::Matrix3d R;
    Eigen::Vector3d p;
    int motion = -1;  // -1: relative to the root
    bool identity = false;  // R = I and p = 0: the link is the moving joint's frame itself
  };
  const std::vector<Motion>& motions() const { return motions_; }
  const std::vector<Tail>& tails() const { return tails_; }

 private:
  friend class ModelBuilder;
  friend std::optional<Model> with_fixed_frame(const Model&, std::string, int,
                                              const Eigen::Isometry3d&);
  std::string name_;
  std::string source_;
  bool controlled_ = true;
  std::vector<Link> links_;
  std::vector<Joint> joints_;
  std::vector<int> q_joint_;
  Eigen::VectorXd lower_, upper_, velocity_, initial_;
  std::vector<Motion> motions_;  // indexed by q
  std::vector<Tail> tails_;      // indexed by frame
};

// Loads a URDF. Problems (unreadable file, malformed XML, missing parent, cycle, unknown joint
// type, NaN in an origin, limits out of order, ...) are added to `diags` with the file, the
// element and its line; the result is nullopt when any of them is an error.
std::optional<Model> load_urdf_file(const std::string& path, Diagnostics& diags,
                                    const LoadOptions& options = {});
// `source_name` is what diagnostics name as the file.
std::optional<Model> load_urdf_string(std::string_view xml, Diagnostics& diags,
                                      const LoadOptions& options = {},
                                      std::string source_name = "<string>");

// A copy of `model` with one more frame, `name`, rigidly attached to frame `parent` at
// `parent_T_frame` (a tool point, a sensor, a laser pointer on a gripper; what pinocchio's addFrame
// does). The frame gets the next index (num_frames() of `model`) and moves with the parent's
// joints. nullopt when the name is a frame already, `parent` is out of range or the offset is
// not finite (callers report which: the model's diagnostics name the file they come from).
std::optional<Model> with_fixed_frame(const Model& model, std::string name, int parent,
                                      const Eigen::Isometry3d& parent_T_frame);

// The workspace for one Model: poses of one configuration. Sized at construction; the
// algorithms never allocate.
struct Data {
  explicit Data(const Model& model);

  // Base placement: pose of the model's root link in the world (SceneElement.location).
  Eigen::Isometry3d world_T_root = Eigen::Isometry3d::Identity();

  // World pose of every frame, filled by forward_kinematics().
  std::vector<Eigen::Isometry3d> frame_pose;
  // World rotation and origin of every moving joint's frame, by q index.
  std::vector<Eigen::Matrix3d> joint_R;
  std::vector<Eigen::Vector3d> joint_p;
  // Scratch for frame_pose_jacobian: one frame's support, leaf first (nq entries).
  std::vector<int> path;
};

enum class Status : std::uint8_t {
  Ok,
  WrongSize,     // q or the Jacobian has the wrong size (see Result::expected / got)
  UnknownFrame,  // frame index out of range (got = the index)
  NotFinite,     // q holds a NaN or an infinity (got = its index)
};

struct Result {
  Status status = Status::Ok;
  int expected = 0;
  int got = 0;
  bool ok() const { return status == Status::Ok; }
};

// "q has 7 entries, expected 17" and the like (allocates: for reports, not for the loop).
std::string describe(const Result& r);

// Every frame's world pose into data.frame_pose.
Result forward_kinematics(const Model& model, Data& data,
                          const Eigen::Ref<const Eigen::VectorXd>& q) noexcept;

// After forward_kinematics().
inline const Eigen::Isometry3d& frame_pose(const Data& data, int frame) {
  return data.frame_pose[static_cast<std::size_t>(frame)];
}

// World-frame geometric Jacobian of `frame` (convention at the top of this file), from the poses
// of the last forward_kinematics(). J must be 6 x nq.
Result frame_jacobian(const Model& model, const Data& data, int frame,
                      Eigen::Ref<Eigen::Matrix<double, 6, Eigen::Dynamic>> J) noexcept;

// Pose and Jacobian of one frame, computing only the joints that move it (the fast path for a
// control loop that needs a few frames). Updates data.joint_R/joint_p along the frame's
// support only; data.frame_pose is left as it was.
Result frame_pose_jacobian(const Model& model, Data& data,
                           const Eigen::Ref<const Eigen::VectorXd>& q, int frame,
                           Eigen::Isometry3d& world_T_frame,
                           Eigen::Ref<Eigen::Matrix<double, 6, Eigen::Dynamic>> J) noexcept;

// Moves the reference point of a twist Jacobian: given J for the velocity of point `from`
// (world coordinates), makes it the velocity of point `to` on the same body:
// v_to = v_from + omega x (to - from).
void change_reference_point(Eigen::Ref<Eigen::Matrix<double, 6, Eigen::Dynamic>> J,
                            const Eigen::Vector3d& from, const Eigen::Vector3d& to) noexcept;

}  // namespace itasc::kinematics
