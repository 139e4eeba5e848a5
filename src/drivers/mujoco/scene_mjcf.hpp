// The scene as one MJCF document: every entity's URDF written as a MuJoCo body tree under its
// SceneElement placement, a velocity servo per robot joint and a (closed later) weld per grasp
// pair. Names are "<entity>/<link or joint>", so MuJoCo's messages name the entity.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "itasc/core/diagnostic.hpp"
#include "itasc/drivers/mujoco.hpp"
#include "itasc/kinematics/model.hpp"
#include "itasc/runtime/io.hpp"

namespace itasc::drivers::detail {

// What the driver needs of an entity besides its MJCF: its kinematics (for the initial
// configuration, the link lines that locate diagnostics and the placement of the root).
struct EntityModel {
  std::string urdf;
  kinematics::KinematicModel kinematics;
};

// Names every MuJoCo object the driver looks up.
std::string mj_name(const std::string& entity, const std::string& element);

struct SceneMjcf {
  std::string xml;
  std::vector<std::string> weld_names;  // by grasp pair
};

// Writes the document. URDF problems MuJoCo would not name well (a package:// or missing mesh,
// a mesh format MuJoCo 2.2 cannot read, a floating or planar joint) are diagnosed here with the
// URDF's file and line; nullopt when any of them is an error.
std::optional<SceneMjcf> write_scene_mjcf(const runtime::DriverContext& context,
                                          const MujocoOptions& options,
                                          const std::vector<EntityModel>& entities,
                                          Diagnostics& diags);

// MuJoCo's compiler message ("Error: ...\nObject name = pr2/r_wrist_roll_link, id = 12, ...")
// as a diagnostic at the URDF (and link line) of the entity it names.
void report_compile_error(const std::string& mujoco_error, const runtime::DriverContext& context,
                          const std::vector<EntityModel>& entities, Diagnostics& diags);

}  // namespace itasc::drivers::detail
