// URDF to KinematicModel. tinyxml2 checks the document first (it knows line numbers and catches what
// urdfdom reports only on stderr, or accepts: NaN origins, limits out of order, cycles), then
// urdfdom parses the values, so that we read exactly what the rest of the ROS world reads.
#include <console_bridge/console.h>
#include <tinyxml2.h>
#include <urdf_parser/urdf_parser.h>

#include <charconv>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <set>

#include "itasc/core/files.hpp"
#include "itasc/core/source.hpp"
#include "itasc/core/suggest.hpp"
#include "itasc/kinematics/model.hpp"

namespace itasc::kinematics {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct XmlLink {
  std::string name;
  int line = 0;
};

struct XmlJoint {
  std::string name;
  std::string type;
  std::string parent;
  std::string child;
  int line = 0;
  const tinyxml2::XMLElement* element = nullptr;
};

enum class ParseNum { Ok, Malformed, NotFinite };

ParseNum parse_double(std::string_view text, double& out) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.front()))) text.remove_prefix(1);
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.remove_suffix(1);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  if (ec == std::errc::result_out_of_range && ptr == text.data() + text.size()) {
    out = std::numeric_limits<double>::infinity();  // 1e400: a number, but not a finite one
    return ParseNum::NotFinite;
  }
  if (ec != std::errc() || ptr != text.data() + text.size() || text.empty()) return ParseNum::Malformed;
  return std::isfinite(out) ? ParseNum::Ok : ParseNum::NotFinite;
}

ParseNum parse_vec3(std::string_view text, Eigen::Vector3d& out) {
  int n = 0;
  bool finite = true;
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
    if (i == text.size()) break;
    std::size_t j = i;
    while (j < text.size() && !std::isspace(static_cast<unsigned char>(text[j]))) ++j;
    if (n == 3) return ParseNum::Malformed;
    double v = 0.0;
    const ParseNum r = parse_double(text.substr(i, j - i), v);
    if (r == ParseNum::Malformed) return r;
    if (r == ParseNum::NotFinite) finite = false;
    out[n++] = v;
    i = j;
  }
  if (n != 3) return ParseNum::Malformed;
  return finite ? ParseNum::Ok : ParseNum::NotFinite;
}

std::string xml_error_text(const tinyxml2::XMLDocument& doc) {
  std::string name = doc.ErrorName();  // XML_ERROR_MISMATCHED_ELEMENT
  constexpr std::string_view prefix = "XML_ERROR_";
  if (name.rfind(prefix, 0) == 0) name = name.substr(prefix.size());
  for (char& c : name) c = c == '_' ? ' ' : static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return name;
}

// urdfdom reports through console_bridge; collect what it says instead of letting it print.
class CaptureLog : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) messages.push_back(text);
  }
  std::vector<std::string> messages;
};

std::mutex& urdfdom_mutex() {
  static std::mutex m;
  return m;
}

std::string joint_path(const std::string& name) { return "joint[" + name + "]"; }
std::string link_path(const std::string& name) { return "link[" + name + "]"; }

Eigen::Isometry3d to_isometry(const urdf::Pose& pose) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Quaterniond q(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z);
  T.linear() = q.toRotationMatrix();
  T.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return T;
}

std::string_view urdfdom_type_name(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE:
      return "revolute";
    case urdf::Joint::CONTINUOUS:
      return "continuous";
    case urdf::Joint::PRISMATIC:
      return "prismatic";
    case urdf::Joint::FIXED:
      return "fixed";
    default:
      return "another type";
  }
}

bool finite_values(const urdf::Joint& j) {
  const urdf::Pose& p = j.parent_to_joint_origin_transform;
  const double v[] = {p.position.x, p.position.y, p.position.z, p.rotation.x, p.rotation.y,
                      p.rotation.z, p.rotation.w, j.axis.x,     j.axis.y,     j.axis.z};
  for (double x : v) {
    if (!std::isfinite(x)) return false;
  }
  if (j.limits) {
    for (double x : {j.limits->lower, j.limits->upper, j.limits->velocity, j.limits->effort}) {
      if (!std::isfinite(x)) return false;
    }
  }
  return true;
}

}  // namespace

// Builds the KinematicModel's internal layout; a friend of KinematicModel.
class ModelBuilder {
 public:
  static std::optional<KinematicModel> build(std::string_view xml, Diagnostics& diags,
                                    const UrdfOptions& options, const std::string& source);
};

std::optional<KinematicModel> ModelBuilder::build(std::string_view xml, Diagnostics& diags,
                                         const UrdfOptions& options, const std::string& source) {
  Diagnostics local;
  auto error = [&](std::string path, std::string message, int line, std::string help = {}) {
    local.error(std::move(path), std::move(message), SourceRegion{source, line, 0}, std::move(help));
  };
  auto finish = [&]() -> std::optional<KinematicModel> {
    diags.append(local);
    return std::nullopt;
  };

  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.data(), xml.size()) != tinyxml2::XML_SUCCESS) {
    error("", "not well-formed XML: " + xml_error_text(doc), doc.ErrorLineNum());
    return finish();
  }
  const tinyxml2::XMLElement* robot = doc.RootElement();
  if (robot == nullptr || std::string_view(robot->Name()) != "robot") {
    error("", std::string("not a URDF: the root element is <") + (robot ? robot->Name() : "") +
                  ">, expected <robot>",
          robot ? robot->GetLineNum() : 1);
    return finish();
  }
  const char* robot_name = robot->Attribute("name");
  if (robot_name == nullptr || *robot_name == '\0') {
    error("robot", "<robot> has no name attribute", robot->GetLineNum());
  }

  // Links.
  std::vector<XmlLink> links;
  std::map<std::string, int, std::less<>> link_of;
  for (auto* el = robot->FirstChildElement("link"); el; el = el->NextSiblingElement("link")) {
    const char* name = el->Attribute("name");
    if (name == nullptr || *name == '\0') {
      error("robot", "a <link> without a name", el->GetLineNum());
      continue;
    }
    if (auto it = link_of.find(name); it != link_of.end()) {
      error(link_path(name),
            "duplicate link name '" + std::string(name) + "' (first defined at line " +
                std::to_string(links[it->second].line) + ")",
            el->GetLineNum());
      continue;
    }
    link_of.emplace(name, static_cast<int>(links.size()));
    links.push_back({name, el->GetLineNum()});
  }
  std::vector<std::string> link_names;
  for (const auto& l : links) link_names.push_back(l.name);
  if (links.empty() && !local.has_errors()) {
    error("robot", "robot '" + std::string(robot_name ? robot_name : "") + "' has no links",
          robot->GetLineNum());
    return finish();
  }

  // Joints.
  static const std::vector<std::string> kTypes = {"revolute", "continuous", "prismatic", "fixed"};
  std::vector<XmlJoint> joints;
  std::map<std::string, int, std::less<>> joint_of;
  for (auto* el = robot->FirstChildElement("joint"); el; el = el->NextSiblingElement("joint")) {
    const int line = el->GetLineNum();
    const char* name_attr = el->Attribute("name");
    if (name_attr == nullptr || *name_attr == '\0') {
      error("robot", "a <joint> without a name", line);
      continue;
    }
    const std::string name = name_attr;
    const std::string path = joint_path(name);
    if (auto it = joint_of.find(name); it != joint_of.end()) {
      error(path,
            "duplicate joint name '" + name + "' (first defined at line " +
                std::to_string(joints[it->second].line) + ")",
            line);
      continue;
    }
    XmlJoint j;
    j.name = name;
    j.line = line;
    j.element = el;
    bool ok = true;
    const char* type = el->Attribute("type");
    if (type == nullptr) {
      error(path, "joint has no type (valid: revolute, continuous, prismatic, fixed)", line);
      ok = false;
    } else {
      j.type = type;
      if (j.type == "floating" || j.type == "planar") {
        error(path,
              "joint type '" + j.type +
                  "' is not supported: itasc models trees of 1-DOF joints (revolute, continuous, "
                  "prismatic, fixed)",
              line, "model a mobile base as prismatic x, prismatic y and a continuous yaw joint");
        ok = false;
      } else if (std::find(kTypes.begin(), kTypes.end(), j.type) == kTypes.end()) {
        error(path,
              "unknown joint type '" + j.type + "' (valid: revolute, continuous, prismatic, fixed)",
              line, did_you_mean(j.type, kTypes));
        ok = false;
      }
    }
    for (const char* role : {"parent", "child"}) {
      const auto* rel = el->FirstChildElement(role);
      const char* link = rel ? rel->Attribute("link") : nullptr;
      if (link == nullptr || *link == '\0') {
        error(path, std::string("joint has no <") + role + " link=\"...\"/>", line);
        ok = false;
        continue;
      }
      if (!link_of.count(link)) {
        error(path + "." + role,
              std::string(role) + " link '" + link + "' of joint '" + name + "' does not exist",
              rel->GetLineNum(), did_you_mean(link, link_names));
        ok = false;
        continue;
      }
      (std::string_view(role) == "parent" ? j.parent : j.child) = link;
    }
    if (ok && j.parent == j.child) {
      error(path, "joint '" + name + "' connects link '" + j.parent + "' to itself", line);
      ok = false;
    }
    if (const auto* origin = el->FirstChildElement("origin")) {
      for (const char* attr : {"xyz", "rpy"}) {
        const char* text = origin->Attribute(attr);
        if (text == nullptr) continue;
        Eigen::Vector3d v;
        const ParseNum r = parse_vec3(text, v);
        if (r == ParseNum::Malformed) {
          error(path + ".origin", std::string(attr) + " is not three numbers: '" + text + "'",
                origin->GetLineNum());
          ok = false;
        } else if (r == ParseNum::NotFinite) {
          error(path + ".origin", std::string(attr) + " is not finite: '" + text + "'",
                origin->GetLineNum());
          ok = false;
        }
      }
    }
    const bool moving = j.type == "revolute" || j.type == "continuous" || j.type == "prismatic";
    if (moving) {
      if (const auto* axis = el->FirstChildElement("axis")) {
        const char* text = axis->Attribute("xyz");
        Eigen::Vector3d v;
        const ParseNum r = text ? parse_vec3(text, v) : ParseNum::Malformed;
        if (r != ParseNum::Ok) {
          error(path + ".axis",
                std::string("axis xyz is ") +
                    (r == ParseNum::NotFinite ? "not finite" : "not three numbers") + ": '" +
                    (text ? text : "") + "'",
                axis->GetLineNum());
          ok = false;
        } else if (v.stableNorm() < 1e-12) {  // stable: the norm of 1e155 0 0 overflows
          error(path + ".axis", "axis is zero: '" + std::string(text) + "'", axis->GetLineNum());
          ok = false;
        }
      }
      const auto* limit = el->FirstChildElement("limit");
      if (limit == nullptr && j.type != "continuous") {
        error(path,
              "a " + j.type + " joint needs <limit lower=\"...\" upper=\"...\" effort=\"...\" "
                              "velocity=\"...\"/>",
              line);
        ok = false;
      }
      if (limit != nullptr) {
        double values[4] = {0.0, 0.0, 0.0, 0.0};
        bool present[4] = {false, false, false, false};
        const char* attrs[4] = {"lower", "upper", "effort", "velocity"};
        for (int k = 0; k < 4; ++k) {
          const char* text = limit->Attribute(attrs[k]);
          if (text == nullptr) continue;
          const ParseNum r = parse_double(text, values[k]);
          if (r != ParseNum::Ok) {
            error(path + ".limit",
                  std::string(attrs[k]) + " is " +
                      (r == ParseNum::NotFinite ? "not finite" : "not a number") + ": '" + text + "'",
                  limit->GetLineNum());
            ok = false;
          } else {
            present[k] = true;
          }
        }
        for (int k : {2, 3}) {
          if (limit->Attribute(attrs[k]) == nullptr) {
            error(path + ".limit",
                  std::string("<limit> has no ") + attrs[k] + " attribute (a URDF limit needs "
                  "effort and velocity)",
                  limit->GetLineNum());
            ok = false;
          }
        }
        if (j.type != "continuous" && values[0] == 0.0 && values[1] == 0.0) {
          local.warning(path + ".limit",
                        "limits [0, 0]: joint '" + name + "' cannot move" +
                            (present[0] || present[1] ? "" : " (lower and upper default to 0)"),
                        SourceRegion{source, limit->GetLineNum(), 0});
        }
        if (j.type != "continuous" && present[0] && present[1] && values[0] > values[1]) {
          error(path + ".limit",
                "lower limit " + std::string(limit->Attribute("lower")) +
                    " is above upper limit " + limit->Attribute("upper"),
                limit->GetLineNum());
          ok = false;
        }
        if (present[3] && values[3] < 0) {
          error(path + ".limit",
                "velocity limit is negative: " + std::string(limit->Attribute("velocity")),
                limit->GetLineNum());
          ok = false;
        }
      }
    }
    if (const auto* mimic = el->FirstChildElement("mimic")) {
      local.warning(path + ".mimic",
                    "mimic is ignored: itasc moves joint '" + name + "' independently",
                    SourceRegion{source, mimic->GetLineNum(), 0});
    }
    joint_of.emplace(name, static_cast<int>(joints.size()));
    if (ok) {
      joints.push_back(std::move(j));
    } else {
      joints.push_back(XmlJoint{name, "", "", "", line, el});  // keeps duplicate detection
    }
  }
  if (local.has_errors()) return finish();

  // The tree: one parent per link, one root, no cycle.
  std::vector<int> parent_joint(links.size(), -1);
  for (std::size_t ji = 0; ji < joints.size(); ++ji) {
    const XmlJoint& j = joints[ji];
    const int c = link_of.at(j.child);
    if (parent_joint[c] >= 0) {
      const XmlJoint& first = joints[parent_joint[c]];
      error(joint_path(j.name),
            "link '" + j.child + "' has two parent joints, '" + first.name + "' (line " +
                std::to_string(first.line) + ") and '" + j.name + "': a URDF is a tree",
            j.line);
      continue;
    }
    parent_joint[c] = static_cast<int>(ji);
  }
  if (local.has_errors()) return finish();
  std::vector<int> roots;
  for (std::size_t l = 0; l < links.size(); ++l)
    if (parent_joint[l] < 0) roots.push_back(static_cast<int>(l));
  // Links whose parent chain never reaches a root lie on (or below) a cycle.
  std::vector<int> state(links.size(), 0);  // 0 unknown, 1 reaches a root, 2 on the current walk
  std::set<int> reported;
  for (std::size_t start = 0; start < links.size(); ++start) {
    std::vector<int> walk;
    int l = static_cast<int>(start);
    while (state[l] == 0 && parent_joint[l] >= 0) {
      state[l] = 2;
      walk.push_back(l);
      l = link_of.at(joints[parent_joint[l]].parent);
    }
    if (state[l] == 2) {  // closed a loop at l
      std::vector<int> cycle;
      auto it = std::find(walk.begin(), walk.end(), l);
      cycle.assign(it, walk.end());
      const int first = *std::min_element(cycle.begin(), cycle.end(), [&](int a, int b) {
        return joints[parent_joint[a]].line < joints[parent_joint[b]].line;
      });
      if (!reported.count(first)) {
        for (int c : cycle) reported.insert(c);
        std::string text;
        std::reverse(cycle.begin(), cycle.end());  // in parent-to-child order
        for (int c : cycle) {
          const XmlJoint& j = joints[parent_joint[c]];
          if (!text.empty()) text += ", ";
          text += "'" + j.name + "' (" + j.parent + " -> " + j.child + ")";
        }
        const XmlJoint& fj = joints[parent_joint[first]];
        error(joint_path(fj.name), "joints form a cycle: " + text + "; a URDF is a tree", fj.line);
      }
    }
    for (int w : walk) state[w] = 1;
  }
  if (local.has_errors()) return finish();
  if (roots.size() != 1) {
    std::string names;
    for (int r : roots) names += (names.empty() ? "'" : ", '") + links[r].name + "'";
    error("robot",
          std::to_string(roots.size()) + " root links (" + names +
              "): a model is one tree",
          robot->GetLineNum(), "connect them with a fixed joint");
    return finish();
  }

  // The values, as urdfdom reads them.
  urdf::ModelInterfaceSharedPtr urdf;
  CaptureLog capture;
  {
    std::lock_guard<std::mutex> lock(urdfdom_mutex());
    console_bridge::useOutputHandler(&capture);
    try {
      urdf = urdf::parseURDF(std::string(xml));
    } catch (const std::exception& e) {
      capture.messages.push_back(e.what());
    }
    console_bridge::restorePreviousOutputHandler();
  }
  if (!urdf) {
    std::string text;
    int line = robot->GetLineNum();
    std::string path = "robot";
    for (const std::string& m : capture.messages) {
      if (!text.empty()) text += "; ";
      text += m;
      // urdfdom names the element in brackets: "... joint [name] ...".
      const auto open = m.find('[');
      const auto close = m.find(']', open);
      if (open != std::string::npos && close != std::string::npos && path == "robot") {
        const std::string name = m.substr(open + 1, close - open - 1);
        if (auto it = joint_of.find(name); it != joint_of.end()) {
          line = joints[it->second].line;
          path = joint_path(name);
        } else if (auto lt = link_of.find(name); lt != link_of.end()) {
          line = links[lt->second].line;
          path = link_path(name);
        }
      }
    }
    if (text.empty()) text = "no details";
    error(path, "urdfdom rejected the URDF: " + text, line);
    return finish();
  }

  // Depth-first order from the root, children in file order.
  std::vector<std::vector<int>> child_joints(links.size());
  for (std::size_t ji = 0; ji < joints.size(); ++ji)
    child_joints[link_of.at(joints[ji].parent)].push_back(static_cast<int>(ji));
  std::vector<int> link_order;
  std::vector<int> stack = {roots[0]};
  while (!stack.empty()) {
    const int l = stack.back();
    stack.pop_back();
    link_order.push_back(l);
    const auto& cj = child_joints[l];
    for (auto it = cj.rbegin(); it != cj.rend(); ++it) stack.push_back(link_of.at(joints[*it].child));
  }

  KinematicModel m;
  m.name_ = robot_name ? robot_name : "";
  m.source_ = source;
  m.controlled_ = options.controlled;
  std::vector<int> new_link(links.size(), -1);
  for (std::size_t k = 0; k < link_order.size(); ++k) new_link[link_order[k]] = static_cast<int>(k);
  for (int old : link_order) {
    Link l;
    l.name = links[old].name;
    l.line = links[old].line;
    if (parent_joint[old] >= 0) {
      const XmlJoint& xj = joints[parent_joint[old]];
      const auto uj = urdf->getJoint(xj.name);
      // tinyxml2 (our checks) and urdfdom's TinyXML (the values) must read the same document; a
      // construct they read differently (a bare '&' in a name) would leave a null joint here.
      const char* differs = nullptr;
      if (!uj) {
        differs = "urdfdom sees no joint of that name";
      } else if (xj.type != urdfdom_type_name(uj->type)) {
        differs = "urdfdom reads another joint type";
      } else if (xj.type != "continuous" && xj.type != "fixed" && !uj->limits) {
        differs = "urdfdom sees no <limit>";
      } else if (!finite_values(*uj)) {
        differs = "urdfdom reads a value that is not finite";
      }
      if (differs != nullptr) {
        error(joint_path(xj.name),
              "joint '" + xj.name + "' reads differently in urdfdom: " + differs, xj.line,
              "write plain XML: names of letters, digits and '_', entities such as &amp; in full");
        return finish();
      }
      Joint j;
      j.name = xj.name;
      j.line = xj.line;
      j.parent_link = new_link[link_of.at(xj.parent)];
      j.child_link = new_link[old];
      j.origin = to_isometry(uj->parent_to_joint_origin_transform);
      switch (uj->type) {
        case urdf::Joint::REVOLUTE: j.type = JointType::Revolute; break;
        case urdf::Joint::CONTINUOUS: j.type = JointType::Continuous; break;
        case urdf::Joint::PRISMATIC: j.type = JointType::Prismatic; break;
        default: j.type = JointType::Fixed; break;
      }
      if (j.moves()) {
        // stableNormalized: normalized() squares first, and 1e155 0 0 became 0 0 0.
        j.axis = Eigen::Vector3d(uj->axis.x, uj->axis.y, uj->axis.z).stableNormalized();
        j.velocity_limit = uj->limits ? uj->limits->velocity : kInf;
        if (j.type == JointType::Continuous) {
          j.lower = -kInf;
          j.upper = kInf;
        } else {
          j.lower = uj->limits->lower;
          j.upper = uj->limits->upper;
        }
        j.controlled = options.controlled;
        j.q_index = static_cast<int>(m.q_joint_.size());
        m.q_joint_.push_back(static_cast<int>(m.joints_.size()));
      }
      l.parent_joint = static_cast<int>(m.joints_.size());
      l.parent_link = j.parent_link;
      m.joints_.push_back(std::move(j));
    }
    m.links_.push_back(std::move(l));
  }

  // Fold fixed joints into the next moving joint's origin and into each link's tail.
  const int nq = m.nq();
  m.motions_.resize(static_cast<std::size_t>(nq));
  m.tails_.resize(m.links_.size());
  m.tails_[0] = {Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), -1, true};
  for (std::size_t li = 1; li < m.links_.size(); ++li) {
    const Link& l = m.links_[li];
    const Joint& j = m.joints_[l.parent_joint];
    const KinematicModel::Tail& up = m.tails_[l.parent_link];
    const Eigen::Matrix3d R = up.R * j.origin.linear();
    const Eigen::Vector3d p = up.R * j.origin.translation() + up.p;
    if (j.moves()) {
      KinematicModel::Motion& mo = m.motions_[j.q_index];
      mo.R = R;
      mo.p = p;
      mo.axis = j.axis;
      mo.parent = up.motion;
      mo.prismatic = j.type == JointType::Prismatic;
      mo.pure_translation = R == Eigen::Matrix3d::Identity();
      mo.kind = KinematicModel::AxisKind::General;
      const Eigen::Vector3d& a = j.axis;
      if (a == Eigen::Vector3d::UnitX()) mo.kind = KinematicModel::AxisKind::PosX;
      if (a == -Eigen::Vector3d::UnitX()) mo.kind = KinematicModel::AxisKind::NegX;
      if (a == Eigen::Vector3d::UnitY()) mo.kind = KinematicModel::AxisKind::PosY;
      if (a == -Eigen::Vector3d::UnitY()) mo.kind = KinematicModel::AxisKind::NegY;
      if (a == Eigen::Vector3d::UnitZ()) mo.kind = KinematicModel::AxisKind::PosZ;
      if (a == -Eigen::Vector3d::UnitZ()) mo.kind = KinematicModel::AxisKind::NegZ;
      m.tails_[li] = {Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), j.q_index, true};
    } else {
      m.tails_[li] = {R, p, up.motion,
                      R == Eigen::Matrix3d::Identity() && p == Eigen::Vector3d::Zero()};
    }
  }

  m.lower_.resize(nq);
  m.upper_.resize(nq);
  m.velocity_.resize(nq);
  m.initial_.resize(nq);
  for (int i = 0; i < nq; ++i) {
    const Joint& j = m.q_joint(i);
    m.lower_[i] = j.lower;
    m.upper_[i] = j.upper;
    m.velocity_[i] = j.velocity_limit;
    m.initial_[i] = std::clamp(0.0, j.lower, j.upper);
  }

  // itasc's extension: <initial_configuration><position joint="..." value="..."/></...>.
  for (auto* ic = robot->FirstChildElement("initial_configuration"); ic;
       ic = ic->NextSiblingElement("initial_configuration")) {
    for (auto* pos = ic->FirstChildElement("position"); pos;
         pos = pos->NextSiblingElement("position")) {
      const int line = pos->GetLineNum();
      const char* jn = pos->Attribute("joint");
      const char* vt = pos->Attribute("value");
      const std::string path = "initial_configuration";
      if (jn == nullptr || vt == nullptr) {
        error(path, "<position> needs joint=\"...\" and value=\"...\"", line);
        continue;
      }
      const auto ji = m.joint_index(jn);
      if (!ji) {
        error(path, "unknown joint '" + std::string(jn) + "'", line, did_you_mean(jn, m.q_names()));
        continue;
      }
      const Joint& j = m.joints_[*ji];
      if (!j.moves()) {
        error(path, "joint '" + j.name + "' is fixed and has no position", line);
        continue;
      }
      double v = 0.0;
      if (parse_double(vt, v) != ParseNum::Ok) {
        error(path, "value of joint '" + j.name + "' is not a finite number: '" + vt + "'", line);
        continue;
      }
      if (v < j.lower || v > j.upper) {
        error(path,
              "value " + std::string(vt) + " of joint '" + j.name + "' is outside its limits [" +
                  std::to_string(j.lower) + ", " + std::to_string(j.upper) + "]",
              line);
        continue;
      }
      m.initial_[j.q_index] = v;
    }
  }
  diags.append(local);
  if (local.has_errors()) return std::nullopt;
  return m;
}

std::optional<KinematicModel> load_urdf_string(std::string_view xml, Diagnostics& diags,
                                      const UrdfOptions& options, std::string source_name) {
  return ModelBuilder::build(xml, diags, options, source_name);
}

std::optional<KinematicModel> load_urdf_file(const std::string& path, Diagnostics& diags,
                                    const UrdfOptions& options) {
  // A regular file of bounded size only: a FIFO or /dev/zero would block or never end.
  const FileText file = read_text_file(path);
  if (!file.ok()) {
    diags.error("",
                file.status == FileStatus::NotFound ? "cannot read URDF file '" + path + "'"
                                                    : "cannot read URDF file: " + file.message,
                SourceRegion{path, 0, 0});
    return std::nullopt;
  }
  return ModelBuilder::build(file.text, diags, options, path);
}

}  // namespace itasc::kinematics
