// Model-defined frames: a robot's or an object's `frames` property adds frames at a fixed offset
// from one of its links (a laser pointer on a gripper, a tool tip, the surface of a table), which
// tasks then name as o1 and o2 like the URDF's own links.
//
//   Robot{name = "youbot", type = "itasc::youBot",
//         config = {{frames = {laser = {link = "arm_link_5", xyz = {0, 0, 0.1}, rpy = {3.14159, 0, 0}}}}}}
//
// xyz (m) and rpy (rad, roll about x, then pitch about y, then yaw about z, as URDF origins) give
// the frame in the link's coordinates; both default to zero. A frame may hang from a frame defined
// before it in the same table.
#include <Eigen/Geometry>
#include <cmath>

#include "itasc/core/suggest.hpp"
#include "model_frames.hpp"
#include "tracing_types.hpp"

namespace itasc::runtime {

PropertySpec frames_property() {
  return PropertySpec("frames", ValueType::Table)
      .no_default()
      .described("frames the model adds, each a fixed offset from a link: {name = {link = "
                 "\"...\", xyz = {x, y, z}, rpy = {roll, pitch, yaw}}} (m, rad), usable as o1/o2 "
                 "like the URDF's links");
}

namespace {

using Kind = PropertyNode::Kind;

// Three numbers into `out`; false after a diagnostic.
bool three(const PropertyNode& n, const std::string& path, Diagnostics& diags,
           Eigen::Vector3d& out) {
  if (n.kind != Kind::Array || n.children.size() != 3) {
    diags.error(path, "expected an array of 3 numbers but got " + n.describe(), n.where);
    return false;
  }
  for (std::size_t i = 0; i < 3; ++i) {
    const PropertyNode& c = n.children[i];
    double v = 0.0;
    if (c.kind == Kind::Real) {
      v = c.real;
    } else if (c.kind == Kind::Integer) {
      v = static_cast<double>(c.integer);
    } else {
      diags.error(path, "element [" + std::to_string(i + 1) + "]: expected a number but got " +
                            c.describe(),
                  c.where);
      return false;
    }
    if (!std::isfinite(v)) {
      diags.error(path, "element [" + std::to_string(i + 1) + "] is not finite", c.where);
      return false;
    }
    out[static_cast<Eigen::Index>(i)] = v;
  }
  return true;
}

}  // namespace

bool add_model_frames(const ConfigValue& frames, kinematics::Model& model,
                      const std::string& urdf, Diagnostics& diags) {
  static const std::vector<std::string> fields = {"link", "xyz", "rpy"};
  bool ok = true;
  for (const PropertyNode& f : frames.nodes) {
    const std::string path = frames.model_path + "." + f.name;
    if (f.kind != Kind::Struct) {
      diags.error(path,
                  "frame '" + f.name + "': expected a struct {link = ..., xyz = ..., rpy = ...} "
                  "but got " + f.describe(),
                  f.where);
      ok = false;
      continue;
    }
    const PropertyNode* link = nullptr;
    Eigen::Vector3d xyz = Eigen::Vector3d::Zero(), rpy = Eigen::Vector3d::Zero();
    bool good = true;
    for (const PropertyNode& m : f.children) {
      const std::string mpath = path + "." + m.name;
      if (m.name == "link") {
        if (m.kind != Kind::Text) {
          diags.error(mpath, "expected a string (a link's name) but got " + m.describe(), m.where);
          good = false;
        }
        link = &m;
      } else if (m.name == "xyz") {
        good = three(m, mpath, diags, xyz) && good;
      } else if (m.name == "rpy") {
        good = three(m, mpath, diags, rpy) && good;
      } else {
        diags.error(mpath, "unknown field '" + m.name + "' of frame '" + f.name + "'", m.where,
                    [&] {
                      const std::string d = did_you_mean(m.name, fields);
                      return d.empty() ? "a frame has link, xyz and rpy" : d;
                    }());
        good = false;
      }
    }
    if (link == nullptr) {
      diags.error(path, "frame '" + f.name + "' names no link", f.where,
                  "add link = \"<a link of " + model.name() + ">\"");
      good = false;
    }
    if (!good) {
      ok = false;
      continue;
    }
    const std::optional<int> parent = model.frame_index(link->text);
    if (!parent) {
      diags.error(path + ".link", "no link '" + link->text + "' in " + urdf, link->where,
                  did_you_mean(link->text, model.frame_names()));
      ok = false;
      continue;
    }
    if (model.frame_index(f.name)) {
      diags.error(path, "frame '" + f.name + "' is a link of " + urdf + " already", f.where,
                  "give the new frame another name");
      ok = false;
      continue;
    }
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = xyz;
    T.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    std::optional<kinematics::Model> with = kinematics::with_fixed_frame(model, f.name, *parent, T);
    if (!with) {  // every reason it refuses is checked above
      diags.error(path, "frame '" + f.name + "' could not be added", f.where);
      ok = false;
      continue;
    }
    model = std::move(*with);
  }
  return ok;
}

}  // namespace itasc::runtime
