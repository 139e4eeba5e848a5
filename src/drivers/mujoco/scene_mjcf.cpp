// URDF (read by urdfdom) to MJCF text. A URDF link is a MuJoCo body; its joint (unless fixed)
// the body's hinge or slide, at the body frame (URDF puts the child link frame on the joint
// frame, MuJoCo's body frame is the same thing). Inertials go across as written, and the
// compiler is told not to guess masses from geometry: a moving link without mass is an error to
// fix in the URDF, not something to make up.
#include "scene_mjcf.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "itasc/core/files.hpp"
#include "itasc/core/source.hpp"

namespace itasc::drivers::detail {

namespace {

// Numbers round-trip exactly.
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string xml_escape(std::string_view s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string pos_attr(const Eigen::Vector3d& p) {
  return num(p.x()) + " " + num(p.y()) + " " + num(p.z());
}
std::string quat_attr(const Eigen::Quaterniond& q) {
  return num(q.w()) + " " + num(q.x()) + " " + num(q.y()) + " " + num(q.z());
}
std::string pose_attrs(const urdf::Pose& p) {
  const Eigen::Quaterniond q(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z);
  return " pos=\"" + pos_attr({p.position.x, p.position.y, p.position.z}) + "\" quat=\"" +
         quat_attr(q.normalized()) + "\"";
}

int link_line(const kinematics::KinematicModel& km, const std::string& link) {
  for (const kinematics::Link& l : km.links()) {
    if (l.name == link) return l.line;
  }
  return 0;
}
int joint_line(const kinematics::KinematicModel& km, const std::string& joint) {
  for (const kinematics::Joint& j : km.joints()) {
    if (j.name == joint) return j.line;
  }
  return 0;
}

// urdfdom reports through console_bridge; the kinematics loader has already diagnosed the file,
// so what urdfdom might say here would only repeat it.
class Quiet : public console_bridge::OutputHandler {
 public:
  void log(const std::string&, console_bridge::LogLevel, const char*, int) override {}
};

struct Writer {
  const runtime::DriverContext& ctx;
  const MujocoOptions& opt;
  Diagnostics& diags;
  std::ostringstream assets, bodies;
  int mesh_count = 0;
  bool failed = false;

  void error(const EntityModel& e, int line, const std::string& message, std::string help = {}) {
    diags.error(ctx.path, message, SourceRegion{e.urdf, line, 0}, std::move(help));
    failed = true;
  }

  // A mesh file as MuJoCo will open it, or "" after a diagnostic.
  std::string mesh_file(const runtime::SceneEntity& se, const EntityModel& e,
                        const std::string& link, const std::string& uri) {
    const int line = link_line(e.kinematics, link);
    std::string path = uri;
    if (path.rfind("package://", 0) == 0) {
      error(e, line,
            "MujocoDriver: entity '" + se.name + "', link '" + link + "': mesh '" + uri +
                "' is a ROS package URI, which the driver cannot resolve",
            "give the mesh as a path relative to the URDF file (or file:///absolute/path)");
      return {};
    }
    if (path.rfind("file://", 0) == 0) path = path.substr(7);
    std::filesystem::path p(path);
    if (p.is_relative()) p = std::filesystem::path(parent_dir(e.urdf)) / p;
    // Confined as every file a model names (itasc/core/files.hpp): inside the URDF's folder,
    // symlinks resolved, a regular file of bounded size.
    const std::string dir = parent_dir(e.urdf);
    const FileRef ref = resolve_model_file(p.string(), "", FileScope::for_model(dir));
    if (ref.status == FileStatus::NotFound) {
      error(e, line,
            "MujocoDriver: entity '" + se.name + "', link '" + link + "': mesh file '" +
                p.string() + "' not found");
      return {};
    }
    if (!ref.ok()) {
      error(e, line, "MujocoDriver: entity '" + se.name + "', link '" + link + "': mesh " + ref.message,
            ref.help);
      return {};
    }
    std::string ext = p.extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext != ".stl" && ext != ".obj" && ext != ".msh") {
      error(e, line,
            "MujocoDriver: entity '" + se.name + "', link '" + link + "': mesh '" + p.string() +
                "' is not a format MuJoCo 2.2 reads (STL, OBJ, MSH)",
            "convert it to STL, e.g. with meshlab or assimp");
      return {};
    }
    return p.string();
  }

  void geoms(const runtime::SceneEntity& se, const EntityModel& e, const urdf::Link& link,
             const std::string& indent) {
    for (const urdf::CollisionSharedPtr& c : link.collision_array) {
      if (!c || !c->geometry) continue;
      std::string g = indent + "<geom" + pose_attrs(c->origin);
      switch (c->geometry->type) {
        case urdf::Geometry::SPHERE: {
          const auto& s = static_cast<const urdf::Sphere&>(*c->geometry);
          g += " type=\"sphere\" size=\"" + num(s.radius) + "\"";
          break;
        }
        case urdf::Geometry::BOX: {
          const auto& b = static_cast<const urdf::Box&>(*c->geometry);
          g += " type=\"box\" size=\"" + num(b.dim.x / 2) + " " + num(b.dim.y / 2) + " " +
               num(b.dim.z / 2) + "\"";
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto& y = static_cast<const urdf::Cylinder&>(*c->geometry);
          g += " type=\"cylinder\" size=\"" + num(y.radius) + " " + num(y.length / 2) + "\"";
          break;
        }
        case urdf::Geometry::MESH: {
          const auto& m = static_cast<const urdf::Mesh&>(*c->geometry);
          const std::string file = mesh_file(se, e, link.name, m.filename);
          if (file.empty()) continue;
          const std::string name = mj_name(se.name, "mesh" + std::to_string(mesh_count++));
          assets << "    <mesh name=\"" << xml_escape(name) << "\" file=\"" << xml_escape(file)
                 << "\" scale=\"" << num(m.scale.x) << " " << num(m.scale.y) << " "
                 << num(m.scale.z) << "\"/>\n";
          g += " type=\"mesh\" mesh=\"" + xml_escape(name) + "\"";
          break;
        }
      }
      bodies << g << "/>\n";
    }
  }

  void body(const runtime::SceneEntity& se, const EntityModel& e, const urdf::Link& link,
            const std::string& placement, int depth) {
    const std::string indent(4 + 2 * depth, ' ');
    bodies << indent << "<body name=\"" << xml_escape(mj_name(se.name, link.name)) << "\""
           << placement << ">\n";
    const std::string in = indent + "  ";
    if (const urdf::JointSharedPtr& j = link.parent_joint; j && depth > 0) {
      const int line = joint_line(e.kinematics, j->name);
      std::string type;
      bool limited = false;
      switch (j->type) {
        case urdf::Joint::REVOLUTE:
          type = "hinge";
          limited = true;
          break;
        case urdf::Joint::CONTINUOUS:
          type = "hinge";
          break;
        case urdf::Joint::PRISMATIC:
          type = "slide";
          limited = true;
          break;
        case urdf::Joint::FIXED:
          break;
        default:
          error(e, line,
                "MujocoDriver: entity '" + se.name + "', joint '" + j->name +
                    "': floating and planar joints are not simulated");
      }
      if (!type.empty()) {
        bodies << in << "<joint name=\"" << xml_escape(mj_name(se.name, j->name)) << "\" type=\""
               << type << "\" axis=\"" << num(j->axis.x) << " " << num(j->axis.y) << " "
               << num(j->axis.z) << "\"";
        if (limited && j->limits) {
          bodies << " limited=\"true\" range=\"" << num(j->limits->lower) << " "
                 << num(j->limits->upper) << "\"";
        } else {
          bodies << " limited=\"false\"";
        }
        if (j->dynamics) {
          bodies << " damping=\"" << num(j->dynamics->damping) << "\" frictionloss=\""
                 << num(j->dynamics->friction) << "\"";
          // MuJoCo's dry friction is a soft constraint: with its default softness a joint held
          // by friction creeps at a speed proportional to the force on it (cm/s under an arm's
          // pull). Stiffer (2 ms, 99.99% impedance), a jammed drawer stays jammed.
          if (j->dynamics->friction > 0.0) {
            bodies << " solreffriction=\"0.002 1\" solimpfriction=\"0.9999 0.9999 0.001\"";
          }
        }
        bodies << "/>\n";
      }
    }
    if (const urdf::InertialSharedPtr& i = link.inertial; i && i->mass > 0.0) {
      // URDF gives the tensor in the inertial origin's frame; MuJoCo's fullinertia (which takes
      // no orientation beside it) is in the body frame: R I R^T. Order: ixx iyy izz ixy ixz iyz.
      const urdf::Pose& o = i->origin;
      const Eigen::Matrix3d R =
          Eigen::Quaterniond(o.rotation.w, o.rotation.x, o.rotation.y, o.rotation.z)
              .normalized()
              .toRotationMatrix();
      Eigen::Matrix3d I;
      I << i->ixx, i->ixy, i->ixz, i->ixy, i->iyy, i->iyz, i->ixz, i->iyz, i->izz;
      const Eigen::Matrix3d B = R * I * R.transpose();
      bodies << in << "<inertial pos=\"" << pos_attr({o.position.x, o.position.y, o.position.z})
             << "\" mass=\"" << num(i->mass) << "\" fullinertia=\"" << num(B(0, 0)) << " "
             << num(B(1, 1)) << " " << num(B(2, 2)) << " " << num(B(0, 1)) << " " << num(B(0, 2))
             << " " << num(B(1, 2)) << "\"/>\n";
    }
    geoms(se, e, link, in);
    for (const urdf::LinkSharedPtr& child : link.child_links) {
      body(se, e, *child, pose_attrs(child->parent_joint->parent_to_joint_origin_transform),
           depth + 1);
    }
    bodies << indent << "</body>\n";
  }
};

}  // namespace

std::string mj_name(const std::string& entity, const std::string& element) {
  return entity + "/" + element;
}

std::optional<SceneMjcf> write_scene_mjcf(const runtime::DriverContext& ctx,
                                          const MujocoOptions& opt,
                                          const std::vector<EntityModel>& entities,
                                          Diagnostics& diags) {
  Writer w{ctx, opt, diags, {}, {}, 0, false};
  for (std::size_t k = 0; k < ctx.entities.size(); ++k) {
    const runtime::SceneEntity& se = ctx.entities[k];
    const EntityModel& e = entities[k];
    const std::optional<std::string> text = read_file(e.urdf);
    urdf::ModelInterfaceSharedPtr urdf;
    if (text) {
      Quiet quiet;
      console_bridge::useOutputHandler(&quiet);
      urdf = urdf::parseURDF(*text);
      console_bridge::restorePreviousOutputHandler();
    }
    if (!urdf || !urdf->getRoot()) {
      w.error(e, 0, "MujocoDriver: entity '" + se.name + "': urdfdom cannot read its URDF");
      continue;
    }
    // The SceneElement places root_link; the URDF's root sits where that puts it.
    Eigen::Isometry3d world_T_root = se.location;
    if (!se.root_link.empty() && se.root_link != urdf->getRoot()->name) {
      const std::optional<int> f = e.kinematics.frame_index(se.root_link);
      if (!f) {
        w.error(e, 0,
                "MujocoDriver: entity '" + se.name + "': no link '" + se.root_link + "' to place");
        continue;
      }
      kinematics::Data data(e.kinematics);
      (void)kinematics::forward_kinematics(e.kinematics, data,
                                           e.kinematics.initial_configuration());
      world_T_root = se.location * kinematics::frame_pose(data, *f).inverse();
    }
    const std::string placement =
        " pos=\"" + pos_attr(world_T_root.translation()) + "\" quat=\"" +
        quat_attr(Eigen::Quaterniond(world_T_root.rotation()).normalized()) + "\"";
    w.bodies << "    <!-- " << xml_escape(se.name) << ": " << xml_escape(e.urdf) << " -->\n";
    w.body(se, e, *urdf->getRoot(), placement, 0);
  }
  if (w.failed) return std::nullopt;

  SceneMjcf out;
  std::ostringstream x;
  x << "<mujoco model=\"itasc_scene\">\n"
    << "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n"
    << "  <option timestep=\"" << num(ctx.period / opt.substeps) << "\" integrator=\""
    << (opt.implicit ? "implicit" : "Euler") << "\" gravity=\"0 0 " << (opt.gravity ? "-9.81" : "0")
    << "\">\n"
    << "    <flag contact=\"" << (opt.contacts ? "enable" : "disable") << "\"/>\n"
    << "  </option>\n";
  const std::string assets = w.assets.str();
  if (!assets.empty()) x << "  <asset>\n" << assets << "  </asset>\n";
  x << "  <worldbody>\n" << w.bodies.str() << "  </worldbody>\n";
  // Joint servos; gains are set after compiling (they depend on the inertia at q0).
  x << "  <actuator>\n";
  for (const runtime::SceneEntity& se : ctx.entities) {
    if (!se.robot) continue;
    for (const runtime::SceneJoint& j : se.joints) {
      const std::string n = xml_escape(mj_name(se.name, j.name));
      x << "    <general name=\"" << n << "\" joint=\"" << n
        << "\" gaintype=\"fixed\" biastype=\"affine\" gainprm=\"1\" biasprm=\"0 0 -1\"/>\n";
    }
  }
  x << "  </actuator>\n";
  if (!ctx.grasp_pairs.empty()) {
    x << "  <equality>\n";
    for (std::size_t p = 0; p < ctx.grasp_pairs.size(); ++p) {
      const runtime::GraspPair& g = ctx.grasp_pairs[p];
      auto body_of = [&](int frame) {
        const std::string& f = ctx.frames[static_cast<std::size_t>(frame)];
        const std::size_t dot = f.find('.');
        return f.substr(0, dot) + "/" + f.substr(dot + 1);
      };
      out.weld_names.push_back("grasp" + std::to_string(p));
      x << "    <weld name=\"" << out.weld_names.back() << "\" body1=\""
        << xml_escape(body_of(g.tool_frame)) << "\" body2=\"" << xml_escape(body_of(g.object_frame))
        << "\" active=\"false\" solref=\"" << num(opt.weld_time_constant)
        << " 1\" solimp=\"0.999 0.9999 0.001\"/>\n";
    }
    x << "  </equality>\n";
  }
  x << "</mujoco>\n";
  out.xml = x.str();
  return out;
}

void report_compile_error(const std::string& err, const runtime::DriverContext& ctx,
                          const std::vector<EntityModel>& entities, Diagnostics& diags) {
  // "Error: <what>\nObject name = <name>, id = ..., line = ..."
  std::string what = err;
  if (what.rfind("Error: ", 0) == 0) what = what.substr(7);
  std::string object;
  if (const std::size_t nl = what.find('\n'); nl != std::string::npos) {
    const std::string rest = what.substr(nl + 1);
    what = what.substr(0, nl);
    const std::string key = "Object name = ";
    if (const std::size_t at = rest.find(key); at != std::string::npos) {
      object = rest.substr(at + key.size());
      object = object.substr(0, object.find(','));
    }
  }
  SourceRegion where;
  std::string who = "the scene";
  if (const std::size_t slash = object.find('/'); slash != std::string::npos) {
    const std::string entity = object.substr(0, slash), element = object.substr(slash + 1);
    for (std::size_t k = 0; k < ctx.entities.size(); ++k) {
      if (ctx.entities[k].name != entity) continue;
      const kinematics::KinematicModel& km = entities[k].kinematics;
      int line = link_line(km, element);
      if (line == 0) line = joint_line(km, element);
      where = SourceRegion{entities[k].urdf, line, 0};
      who = "entity '" + entity + "', '" + element + "'";
    }
  }
  diags.error(ctx.path, "MujocoDriver: MuJoCo cannot compile " + who + ": " + what, where,
              what.find("mass and inertia") != std::string::npos
                  ? "give the link (or a link it carries) an <inertial> with mass and inertia"
                  : std::string{});
}

}  // namespace itasc::drivers::detail
