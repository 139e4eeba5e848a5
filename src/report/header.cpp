// The log header: everything about a run that does not change from cycle to cycle, so that a
// report can be made from the log alone, later and elsewhere (each URDF's text goes in).
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "itasc/report/report.hpp"

namespace itasc::report {

using json = nlohmann::ordered_json;

namespace {

json limits(const std::vector<double>& v) {
  json a = json::array();
  for (double x : v) a.push_back(std::isfinite(x) ? json(x) : json(x > 0 ? 1e300 : -1e300));
  return a;
}

}  // namespace

std::string log_header(const RunDescription& run, Diagnostics& diags) {
  json h;
  h["itasc_log"] = 1;
  h["model"] = {{"name", run.name}, {"file", run.file}};
  h["period"] = run.period;
  h["joints"] = {{"names", run.joint_names},
                 {"lower", limits(run.lower)},
                 {"upper", limits(run.upper)},
                 {"velocity", limits(run.velocity)}};
  h["object_joints"] = {{"names", run.object_joint_names}};
  h["scene"] = json::array();
  for (const runtime::SceneEntity& e : run.scene) {
    std::string text;
    if (!e.urdf.empty()) {
      std::ifstream in(e.urdf, std::ios::binary);
      std::ostringstream s;
      s << in.rdbuf();
      if (in) {
        text = s.str();
      } else {
        diags.warning("", "the report shows " + e.name + " without links: cannot read " + e.urdf);
      }
    }
    json loc = json::array();
    const Eigen::Matrix4d M = e.location.matrix();
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 4; ++r) loc.push_back(M(r, c));  // column-major, as three.js reads it
    }
    json joints = json::array();
    for (const runtime::SceneJoint& j : e.joints) joints.push_back(j.name);
    h["scene"].push_back({{"name", e.name}, {"robot", e.robot}, {"urdf", text},
                          {"root_link", e.root_link}, {"location", loc}, {"joints", joints},
                          {"offset", e.offset}});
  }
  h["tasks"] = json::array();
  for (const RunDescription::Task& t : run.tasks) {
    json task = {{"name", t.name}, {"feature", t.feature}, {"priority", t.priority}};
    if (t.feature) {
      task["o1"] = {{"entity", t.o1_entity}, {"frame", t.o1_frame}};
      task["o2"] = {{"entity", t.o2_entity}, {"frame", t.o2_frame}};
    }
    h["tasks"].push_back(task);
  }
  h["transitions"] = json::object();
  for (const auto& [k, v] : run.transition_source) h["transitions"][k] = v;
  return h.dump(-1, ' ', false, json::error_handler_t::replace);
}

}  // namespace itasc::report
