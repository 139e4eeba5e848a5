// `itasc robot FILE.urdf|NAME`: a robot or object model as a user wants to see it (joints, limits,
// the frames a model may reference), and with --frame the frame's world pose and Jacobian.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <ostream>

#include "command.hpp"
#include "itasc/core/diagnostic.hpp"
#include "itasc/core/source.hpp"
#include "itasc/core/suggest.hpp"
#include "itasc/kinematics/model.hpp"
#include "shipped_robots.hpp"

namespace itasc::cli {
namespace {

namespace kin = itasc::kinematics;

std::string make_usage() {
  std::string u =
      "usage: itasc robot <FILE.urdf | NAME> [--q v1,v2,...] [--frame LINK] [--format text|json]\n"
      "\n"
      "Shows a robot or object model: its joints in q order (type, axis, limits), its frames\n"
      "(every link; a model references them as <entity>.<link>), and with --frame the world pose\n"
      "and Jacobian of that frame at the configuration --q (default: the model's initial\n"
      "configuration), the root placed at the world origin.\n"
      "\n"
      "  --q v1,v2,...       joint positions in q order (radians, metres), one per moving joint\n"
      "  --frame LINK        the frame whose pose and Jacobian to print\n"
      "  --format text|json  output form (default text)\n"
      "\n"
      "Jacobian: 6 x nq, rows vx vy vz (velocity of the frame's origin) and wx wy wz (angular\n"
      "velocity), both in world coordinates; text output prints one line per joint (column).\n"
      "\n"
      "NAME is a shipped model's component type or one of its other names, exactly as a model\n"
      "may write them in a Robot or Object type:\n";
  for (const ShippedRobot& t : shipped_robots()) {
    std::string line = "  " + t.name;
    line.resize(22, ' ');
    u += line + t.description + "\n";
    std::string names;
    for (const std::string& a : t.aliases) names += (names.empty() ? "" : ", ") + a;
    if (!names.empty()) u += std::string(22, ' ') + "also: " + names + "\n";
  }
  u += "\nexit status: 0 ok, 1 the URDF has errors, 2 usage or unreadable file\n";
  return u;
}

const std::string& usage_text() {
  static const std::string u = make_usage();
  return u;
}

std::string num(double v, const char* fmt = "%.6g") {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, std::abs(v) < 1e-12 ? 0.0 : v);  // no "-0" from round-off
  return buf;
}

std::string jnum(double v) {
  if (!std::isfinite(v)) return "null";
  return num(v, "%.17g");
}

std::string vec3(const Eigen::Vector3d& v) {
  return "(" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + ")";
}

std::string jvec(const double* v, int n) {
  std::string s = "[";
  for (int i = 0; i < n; ++i) s += (i ? ", " : "") + jnum(v[i]);
  return s + "]";
}

std::string jstr(std::string_view s) { return "\"" + json_escape(s) + "\""; }

Eigen::Vector3d rpy_of(const Eigen::Matrix3d& R) {
  // URDF convention: R = Rz(yaw) Ry(pitch) Rx(roll).
  const Eigen::Vector3d e = R.eulerAngles(2, 1, 0);
  Eigen::Vector3d rpy(e[2], e[1], e[0]);
  // Prefer |pitch| <= pi/2, the form URDF files use.
  if (std::abs(rpy[1]) > M_PI / 2) {
    rpy = Eigen::Vector3d(rpy[0] + M_PI, M_PI - rpy[1], rpy[2] + M_PI);
    for (int i = 0; i < 3; ++i) rpy[i] = std::remainder(rpy[i], 2 * M_PI);
  }
  return rpy;
}

const char* unit_of(const kin::Joint& j) { return j.type == kin::JointType::Prismatic ? "m" : "rad"; }

bool parse_q(const std::string& text, std::vector<double>& out) {
  std::size_t i = 0;
  while (i <= text.size()) {
    const std::size_t j = std::min(text.find(',', i), text.size());
    std::string item = text.substr(i, j - i);
    while (!item.empty() && item.front() == ' ') item.erase(item.begin());
    while (!item.empty() && item.back() == ' ') item.pop_back();
    if (!item.empty() && item.front() == '+') item.erase(item.begin());
    double v = 0.0;
    const auto [p, ec] = std::from_chars(item.data(), item.data() + item.size(), v);
    if (item.empty() || ec != std::errc() || p != item.data() + item.size() || !std::isfinite(v))
      return false;
    out.push_back(v);
    i = j + 1;
  }
  return true;
}

void print_text(std::ostream& out, const kin::KinematicModel& m) {
  int fixed = 0;
  for (const kin::Joint& j : m.joints()) fixed += j.moves() ? 0 : 1;
  out << "robot '" << m.name() << "' from " << m.source() << "\n";
  out << "  " << m.nq() << " moving joint" << (m.nq() == 1 ? "" : "s") << " ("
      << (m.controlled() ? "controlled: a Robot" : "not controlled: an Object") << "), " << fixed
      << " fixed, " << m.num_frames() << " frames; root frame " << m.links()[0].name << "\n\n";
  if (m.nq() > 0) {
    out << "joints in q order:\n";
    for (int i = 0; i < m.nq(); ++i) {
      const kin::Joint& j = m.q_joint(i);
      std::string line = "  q[" + std::to_string(i) + "]";
      line.resize(8, ' ');
      line += " " + j.name;
      line.resize(std::max<std::size_t>(line.size() + 1, 33), ' ');
      line += std::string(kin::joint_type_name(j.type));
      line.resize(std::max<std::size_t>(line.size() + 1, 45), ' ');
      line += "axis " + vec3(j.axis);
      line.resize(std::max<std::size_t>(line.size() + 1, 66), ' ');
      if (j.type == kin::JointType::Continuous) {
        line += "no position limits";
      } else {
        line += "[" + num(j.lower) + ", " + num(j.upper) + "] " + unit_of(j);
      }
      line.resize(std::max<std::size_t>(line.size() + 1, 94), ' ');
      line += "velocity " + num(j.velocity_limit) + " " + unit_of(j) + "/s";
      line.resize(std::max<std::size_t>(line.size() + 1, 118), ' ');
      line += "initial " + num(m.initial_configuration()[i]);
      out << line << "\n";
    }
    out << "\n";
  }
  out << "frames (a model references each as <entity>.<frame>, e.g. " << m.name() << "."
      << m.links().back().name << "), each under its parent with the joint between them:\n";
  // Depth of each link for the indentation.
  std::vector<int> depth(static_cast<std::size_t>(m.num_frames()), 0);
  for (int l = 1; l < m.num_frames(); ++l) depth[l] = depth[m.links()[l].parent_link] + 1;
  for (int l = 0; l < m.num_frames(); ++l) {
    const kin::Link& link = m.links()[l];
    std::string line(static_cast<std::size_t>(2 + 2 * depth[l]), ' ');
    line += link.name;
    if (link.parent_joint >= 0) {
      const kin::Joint& j = m.joints()[link.parent_joint];
      line += "  <- " + j.name + " (" + std::string(kin::joint_type_name(j.type));
      if (j.moves()) line += ", q[" + std::to_string(j.q_index) + "]";
      line += ")";
    }
    out << line << "\n";
  }
}

void print_json_model(std::ostream& out, const kin::KinematicModel& m) {
  out << "{\n  \"robot\": " << jstr(m.name()) << ",\n  \"file\": " << jstr(m.source())
      << ",\n  \"controlled\": " << (m.controlled() ? "true" : "false") << ",\n  \"nq\": " << m.nq()
      << ",\n  \"root\": " << jstr(m.links()[0].name) << ",\n  \"joints\": [";
  for (std::size_t k = 0; k < m.joints().size(); ++k) {
    const kin::Joint& j = m.joints()[k];
    const Eigen::Vector3d xyz = j.origin.translation();
    const Eigen::Vector3d rpy = rpy_of(j.origin.linear());
    out << (k ? ",\n" : "\n") << "    {\"name\": " << jstr(j.name) << ", \"type\": "
        << jstr(kin::joint_type_name(j.type)) << ", \"parent\": "
        << jstr(m.links()[j.parent_link].name) << ", \"child\": " << jstr(m.links()[j.child_link].name)
        << ", \"origin\": {\"xyz\": " << jvec(xyz.data(), 3) << ", \"rpy\": " << jvec(rpy.data(), 3)
        << "}";
    if (j.moves()) {
      out << ", \"q_index\": " << j.q_index << ", \"axis\": " << jvec(j.axis.data(), 3)
          << ", \"lower\": " << jnum(j.lower) << ", \"upper\": " << jnum(j.upper)
          << ", \"velocity\": " << jnum(j.velocity_limit) << ", \"controlled\": "
          << (j.controlled ? "true" : "false") << ", \"initial\": "
          << jnum(m.initial_configuration()[j.q_index]);
    }
    out << "}";
  }
  out << "\n  ],\n  \"frames\": [";
  for (int l = 0; l < m.num_frames(); ++l) {
    const kin::Link& link = m.links()[l];
    out << (l ? ",\n" : "\n") << "    {\"name\": " << jstr(link.name) << ", \"parent\": "
        << (link.parent_link >= 0 ? jstr(m.links()[link.parent_link].name) : "null")
        << ", \"joint\": " << (link.parent_joint >= 0 ? jstr(m.joints()[link.parent_joint].name) : "null")
        << "}";
  }
  out << "\n  ]";
}

int run_robot(std::span<const std::string> args, std::ostream& out, std::ostream& err) {
  std::string target, frame_name, q_text;
  bool json = false, have_q = false;
  const std::string& usage = usage_text();
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](std::string& v) {
      if (i + 1 >= args.size()) return false;
      v = args[++i];
      return true;
    };
    std::string v;
    if (a == "--format") {
      if (!value(v) || (v != "text" && v != "json")) {
        err << "itasc robot: --format takes text or json\n\n" << usage;
        return kUsage;
      }
      json = v == "json";
    } else if (a == "--q") {
      if (!value(q_text)) {
        err << "itasc robot: --q takes comma-separated joint positions\n\n" << usage;
        return kUsage;
      }
      have_q = true;
    } else if (a == "--frame") {
      if (!value(frame_name)) {
        err << "itasc robot: --frame takes a link name\n\n" << usage;
        return kUsage;
      }
    } else if (a.size() > 1 && a[0] == '-' && !std::isdigit(static_cast<unsigned char>(a[1]))) {
      err << "itasc robot: unknown option '" << a << "'\n\n" << usage;
      return kUsage;
    } else if (target.empty()) {
      target = a;
    } else {
      err << "itasc robot: one model at a time (got '" << target << "' and '" << a << "')\n";
      return kUsage;
    }
  }
  if (target.empty()) {
    err << usage;
    return kUsage;
  }
  const std::optional<RobotArgument> arg = resolve_robot_argument(target);
  if (!arg || !read_file(arg->urdf)) {
    std::string help = did_you_mean(target, shipped_robot_names());
    err << "itasc robot: cannot read '" << target << "': neither a readable URDF file nor a shipped model"
        << (help.empty() ? "" : " (" + help + ")") << "\n";
    return kUsage;
  }
  kin::UrdfOptions options;
  options.controlled = arg->controlled;
  Diagnostics diags;
  const auto model = kin::load_urdf_file(arg->urdf, diags, options);
  if (!model) {
    if (json) {
      render_json(out, diags);
    } else {
      render_text(err, diags);
    }
    return kModelErrors;
  }
  if (!diags.empty() && !json) render_text(err, diags);

  // The configuration and the frame.
  Eigen::VectorXd q = model->initial_configuration();
  if (have_q) {
    std::vector<double> values;
    if (!parse_q(q_text, values)) {
      err << "itasc robot: --q '" << q_text << "' is not a comma-separated list of numbers\n";
      return kUsage;
    }
    if (static_cast<int>(values.size()) != model->nq()) {
      err << "itasc robot: --q has " << values.size() << " value" << (values.size() == 1 ? "" : "s")
          << ", the model has " << model->nq() << " moving joints (in q order:";
      for (const std::string& n : model->q_names()) err << " " << n;
      err << ")\n";
      return kUsage;
    }
    for (int i = 0; i < model->nq(); ++i) q[i] = values[static_cast<std::size_t>(i)];
  }
  std::optional<int> frame;
  if (!frame_name.empty()) {
    frame = model->frame_index(frame_name);
    if (!frame) {
      const std::string help = did_you_mean(frame_name, model->frame_names());
      err << "itasc robot: '" << model->name() << "' has no frame '" << frame_name << "'"
          << (help.empty() ? "" : " (" + help + ")") << "\n";
      return kUsage;
    }
  }
  std::string limit_warning;
  for (int i = 0; i < model->nq(); ++i) {
    const kin::Joint& j = model->q_joint(i);
    if (q[i] < j.lower || q[i] > j.upper) {
      limit_warning += "  warning: q[" + std::to_string(i) + "] = " + num(q[i]) + " is outside the limits of " +
                       j.name + " [" + num(j.lower) + ", " + num(j.upper) + "]\n";
    }
  }

  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, model->nq());
  if (frame) {
    kin::Data data(*model);
    kin::Result r = kin::forward_kinematics(*model, data, q);
    if (r.ok()) r = kin::frame_jacobian(*model, data, *frame, J);
    if (!r.ok()) {
      err << "itasc robot: " << kin::describe(r) << "\n";
      return kUsage;
    }
    pose = kin::frame_pose(data, *frame);
  }

  if (json) {
    print_json_model(out, *model);
    if (frame) {
      out << ",\n  \"frame\": {\n    \"name\": " << jstr(frame_name) << ",\n    \"q\": "
          << jvec(q.data(), model->nq()) << ",\n    \"position\": "
          << jvec(pose.translation().data(), 3) << ",\n    \"rotation\": [";
      for (int r = 0; r < 3; ++r) {
        const Eigen::Vector3d row = pose.linear().row(r).transpose();
        out << (r ? ", " : "") << jvec(row.data(), 3);
      }
      const Eigen::Vector3d rpy = rpy_of(pose.linear());
      out << "],\n    \"rpy\": " << jvec(rpy.data(), 3)
          << ",\n    \"jacobian_convention\": \"6 x nq; rows vx vy vz wx wy wz: velocity of the frame "
             "origin and angular velocity in world coordinates\",\n    \"jacobian\": [";
      for (int r = 0; r < 6; ++r) {
        const Eigen::VectorXd row = J.row(r).transpose();
        out << (r ? ",\n      " : "\n      ") << jvec(row.data(), model->nq());
      }
      out << "\n    ]\n  }";
    }
    out << "\n}\n";
    return kOk;
  }
  print_text(out, *model);
  if (frame) {
    const Eigen::Vector3d rpy = rpy_of(pose.linear());
    out << "\nframe " << frame_name << " at q = " << (have_q ? "--q" : "the initial configuration")
        << ", root at the world origin:\n";
    out << limit_warning;
    out << "  position  " << vec3(pose.translation()) << " m\n";
    out << "  rpy       " << vec3(rpy) << " rad (URDF convention: Rz(yaw) Ry(pitch) Rx(roll))\n";
    out << "  rotation  ";
    for (int r = 0; r < 3; ++r) {
      const Eigen::Vector3d row = pose.linear().row(r).transpose();
      out << (r ? "            " : "") << "[" << num(row.x(), "% .6f") << "  " << num(row.y(), "% .6f")
          << "  " << num(row.z(), "% .6f") << "]\n";
    }
    const auto support = model->frame_support(*frame);
    out << "\nJacobian of " << frame_name << " (6 x " << model->nq()
        << "; velocity of its origin and angular velocity, world coordinates), one line per joint:\n";
    out << "                                       vx         vy         vz         wx         wy   "
           "      wz\n";
    for (int i = 0; i < model->nq(); ++i) {
      std::string line = "  q[" + std::to_string(i) + "] " + model->q_joint(i).name;
      line.resize(std::max<std::size_t>(line.size() + 1, 32), ' ');
      for (int r = 0; r < 6; ++r) line += num(J(r, i), "% 10.5f") + " ";
      if (std::find(support.begin(), support.end(), i) == support.end()) line += " (does not move it)";
      out << line << "\n";
    }
  } else if (!limit_warning.empty()) {
    out << limit_warning;
  }
  return kOk;
}

const CommandRegistrar reg{{"robot", "show a robot or object model, a frame's pose and Jacobian",
                            usage_text(), run_robot}};

}  // namespace
}  // namespace itasc::cli
