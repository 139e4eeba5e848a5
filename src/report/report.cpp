// The report generator: reads the log line by line (a 60 s run at 1 kHz is 60k lines and some
// hundred MB), reduces every series to min/max envelopes of a few thousand buckets (so a joint
// touching its limit for one cycle still shows) and a few thousand replay frames, and writes
// one HTML file with the viewer bundle inlined.
#include "itasc/report/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string_view>
#include <vector>

#include "bundle.hpp"

namespace itasc::report {

using nlohmann::json;

namespace {

// Six significant digits are plenty on screen and keep the file small (the JSON writer prints
// the shortest text that reads back as the same double).
double shorten(double v) {
  if (!std::isfinite(v)) return v;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return std::strtod(buf, nullptr);
}

constexpr std::string_view kOutcomePrefix = "{\"itasc_outcome\"";

json finite_or_null(double v) { return std::isfinite(v) ? json(shorten(v)) : json(nullptr); }

// One series reduced to buckets of `per` samples: the smallest and largest value of each.
struct Envelope {
  std::vector<double> min, max;
  double cur_min = std::numeric_limits<double>::infinity();
  double cur_max = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (std::isnan(v)) return;
    cur_min = std::min(cur_min, v);
    cur_max = std::max(cur_max, v);
  }
  void close() {
    min.push_back(cur_min);
    max.push_back(cur_max);
    cur_min = std::numeric_limits<double>::infinity();
    cur_max = -std::numeric_limits<double>::infinity();
  }
  json to_json(bool with_min) const {
    json j;
    j["max"] = json::array();
    for (double v : max) j["max"].push_back(finite_or_null(v));
    if (with_min) {
      j["min"] = json::array();
      for (double v : min) j["min"].push_back(finite_or_null(v));
    }
    return j;
  }
};

struct ChartTrack {
  std::string name;
  std::string state;  // active leaf, fully qualified
  double since = 0.0;
  std::string from;
  std::string where;    // "file:line" of the transition that entered `state` (from the log)
  std::string via;      // the state that transition left (a state over within a cycle shows)
  std::string entered;  // the state the log's last `entered` record names, and its line:
  std::string entered_where, entered_from;
  json segments = json::array();
};

// The segment of `track`'s current state, from its start to `t1`.
json segment(const ChartTrack& track, double t1) {
  json s = {{"t0", shorten(track.since)}, {"t1", shorten(t1)}, {"state", track.state},
            {"from", track.from}};
  if (!track.where.empty()) s["where"] = track.where;
  if (!track.via.empty() && track.via != track.from) s["via"] = track.via;
  return s;
}

json parse_line(const std::string& line, const std::string& path, std::size_t lineno,
                Diagnostics& diags) {
  json j = json::parse(line, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) {
    diags.error("", "not a JSON object: an itasc log has one record per line",
                SourceRegion{path, static_cast<int>(lineno), 0});
    return json();
  }
  return j;
}

double number(const json& j, const char* key) {
  auto it = j.find(key);
  if (it == j.end() || !it->is_number()) return std::numeric_limits<double>::quiet_NaN();
  return it->get<double>();
}

std::vector<double> numbers(const json& j, const char* key) {
  std::vector<double> v;
  auto it = j.find(key);
  if (it == j.end() || !it->is_array()) return v;
  v.reserve(it->size());
  for (const json& x : *it) {
    v.push_back(x.is_number() ? x.get<double>() : std::numeric_limits<double>::quiet_NaN());
  }
  return v;
}

// "</script>" inside the data must not end the script element: JSON allows "\/" for "/".
std::string script_safe(std::string s) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '<' && i + 1 < s.size() && s[i + 1] == '/') {
      out += "<\\/";
      ++i;
    } else {
      out += s[i];
    }
  }
  return out;
}

std::string html_escape(std::string_view s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace

std::string log_outcome(const Outcome& o) {
  // Key order kept: the reader recognises the line by its first key without parsing it.
  nlohmann::ordered_json j;
  j["itasc_outcome"] = 1;
  j["completed"] = o.completed;
  j["duration_elapsed"] = o.duration_elapsed;
  j["final_state"] = o.final_state;
  j["time"] = o.time;
  j["cycles"] = o.cycles;
  j["summary"] = o.summary;
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

bool write_report(const std::string& log_path, const std::string& html_path,
                  const ReportOptions& options, Diagnostics& diags) {
  std::ifstream in(log_path, std::ios::binary);
  if (!in) {
    diags.error("", "cannot read the log " + log_path);
    return false;
  }
  // Two passes: count the records first, so the buckets are even and nothing is kept per cycle.
  std::size_t records = 0;
  {
    std::string line;
    std::size_t lineno = 0;
    while (std::getline(in, line)) {
      ++lineno;
      if (lineno == 1 || line.empty()) continue;
      if (line.rfind(kOutcomePrefix, 0) == 0) continue;
      ++records;
    }
  }
  in.clear();
  in.seekg(0);
  std::string line;
  std::size_t lineno = 0;
  if (!std::getline(in, line)) {
    diags.error("", "the log is empty", SourceRegion{log_path, 1, 0});
    return false;
  }
  ++lineno;
  json header = parse_line(line, log_path, lineno, diags);
  if (header.is_null()) return false;
  if (!header.contains("itasc_log")) {
    diags.error("", "the first line is not an itasc log header (a log of `itasc run --log "
                    "FILE.jsonl` begins with one)",
                SourceRegion{log_path, 1, 0},
                "write the log again with this version of itasc");
    return false;
  }
  if (records == 0) {
    diags.error("", "the log has a header but no cycle records", SourceRegion{log_path, 1, 0});
    return false;
  }
  const std::vector<std::string> joint_names =
      header["joints"].value("names", std::vector<std::string>{});
  const std::vector<double> lower = numbers(header["joints"], "lower");
  const std::vector<double> upper = numbers(header["joints"], "upper");
  const std::vector<double> vmax = numbers(header["joints"], "velocity");
  const std::size_t n = joint_names.size();
  if (lower.size() != n || upper.size() != n || vmax.size() != n) {
    diags.error("header.joints", "joint limits for " + std::to_string(n) +
                                     " joints expected, got lower " + std::to_string(lower.size()) +
                                     ", upper " + std::to_string(upper.size()) + ", velocity " +
                                     std::to_string(vmax.size()),
                SourceRegion{log_path, 1, 0});
    return false;
  }
  std::vector<std::string> task_names;
  std::vector<bool> task_feature;
  for (const json& t : header["tasks"]) {
    task_names.push_back(t.value("name", ""));
    task_feature.push_back(t.value("feature", false));
  }
  const std::size_t nt = task_names.size();

  const std::size_t per = std::max<std::size_t>(1, (records + options.max_points - 1) / options.max_points);
  // Frames at 0, step, 2 step, ... and the last record: at most max_frames in all.
  const std::size_t gaps = std::max<std::size_t>(1, options.max_frames - 1);
  const std::size_t frame_step = std::max<std::size_t>(1, (records - 1 + gaps - 1) / gaps);

  std::vector<double> bucket_t;
  std::vector<Envelope> q_rel(n), qdot_rel(n), task_err(nt), task_rot(nt), levels;
  struct LevelStatus {
    std::size_t cycles = 0;  // records in which the level's status was not "ok"
    double first_time = 0.0;
    std::string first;
  };
  std::vector<LevelStatus> level_status;
  Envelope clamps;
  std::vector<bool> enabled_at_end(nt, true);
  json replay_t = json::array(), replay_q = json::array(), replay_oq = json::array(),
       replay_grasp = json::array();
  std::map<std::string, ChartTrack> charts;
  std::vector<std::string> chart_order;
  json events = json::array();
  json grasp = nullptr;
  json outcome;
  double last_time = 0.0, last_clamps = 0.0;
  std::size_t k = 0;  // record index
  std::size_t in_bucket = 0;

  auto frame_ref = [&](const json& task, const char* key) {
    const json& f = task[key];
    return json{{"entity", f.value("entity", "")}, {"frame", f.value("frame", "")}};
  };

  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    json r = parse_line(line, log_path, lineno, diags);
    if (r.is_null()) return false;
    if (line.rfind(kOutcomePrefix, 0) == 0) {
      outcome = r;
      continue;
    }
    const double t = number(r, "time");
    if (!std::isfinite(t)) {
      diags.error("", "a cycle record without a finite `time`", SourceRegion{log_path, static_cast<int>(lineno), 0});
      return false;
    }
    const std::vector<double> q = numbers(r, "q");
    const std::vector<double> qd = numbers(r, "qdot");
    if (q.size() != n || qd.size() != n) {
      diags.error("", "q and qdot of " + std::to_string(n) + " joints expected (the header's), got " +
                          std::to_string(q.size()) + " and " + std::to_string(qd.size()),
                  SourceRegion{log_path, static_cast<int>(lineno), 0});
      return false;
    }
    if (in_bucket == 0) bucket_t.push_back(t);
    for (std::size_t j = 0; j < n; ++j) {
      // Continuous joints (the header writes their infinite limits as +-1e300) have no band.
      const double range = upper[j] - lower[j];
      q_rel[j].add(std::isfinite(range) && range > 0 && range < 1e299 ? (q[j] - lower[j]) / range
                                                      : std::numeric_limits<double>::quiet_NaN());
      qdot_rel[j].add(vmax[j] > 0 ? qd[j] / vmax[j] : std::numeric_limits<double>::quiet_NaN());
    }
    const json& tasks = r["tasks"];
    for (std::size_t i = 0; i < nt; ++i) {
      auto it = tasks.find(task_names[i]);
      if (it == tasks.end()) continue;
      task_err[i].add(number(*it, "position_error"));
      task_rot[i].add(number(*it, "orientation_error"));
      enabled_at_end[i] = it->value("enabled", true);
    }
    const double c = number(r, "clamps");
    // The log counts clamps since the start; the plot shows them per cycle.
    clamps.add(std::isfinite(c) ? c - last_clamps : 0.0);
    if (std::isfinite(c)) last_clamps = c;
    if (r.contains("solver")) {
      const std::vector<double> res = numbers(r["solver"], "residual");
      if (levels.size() < res.size()) {
        // A level seen for the first time: nothing in the buckets already closed.
        const std::size_t closed = bucket_t.size() - 1;
        const double nan = std::numeric_limits<double>::quiet_NaN();
        for (std::size_t l = levels.size(); l < res.size(); ++l) {
          Envelope e;
          e.min.assign(closed, nan);
          e.max.assign(closed, nan);
          levels.push_back(std::move(e));
        }
      }
      for (std::size_t l = 0; l < res.size(); ++l) levels[l].add(res[l]);
      // Each level's own outcome: the cycles it was not "ok", the first of them and why.
      if (auto st = r["solver"].find("status"); st != r["solver"].end() && st->is_array()) {
        if (level_status.size() < st->size()) level_status.resize(st->size());
        for (std::size_t l = 0; l < st->size(); ++l) {
          const json& v = (*st)[l];
          if (!v.is_string() || v.get<std::string>() == "ok") continue;
          LevelStatus& ls = level_status[l];
          if (ls.cycles++ == 0) {
            ls.first_time = t;
            ls.first = v.get<std::string>();
          }
        }
      }
    }
    // Events; a grasp is shown from e_grasped to e_released.
    if (auto ev = r.find("events"); ev != r.end() && ev->is_string() && !ev->get<std::string>().empty()) {
      std::istringstream words(ev->get<std::string>());
      std::string e;
      while (words >> e) {
        events.push_back({{"t", shorten(t)}, {"name", e}});
        if (e == "e_grasped" && r.contains("grasp")) grasp = r["grasp"];
        if (e == "e_grasped" && !r.contains("grasp")) grasp = header.value("grasp_frame", json(nullptr));
        if (e == "e_released") grasp = nullptr;
      }
    }
    // The transitions taken in this cycle (itasc run writes where each is written).
    if (auto en = r.find("entered"); en != r.end() && en->is_array()) {
      for (const json& x : *en) {
        if (!x.is_object() || !x.contains("chart") || !x["chart"].is_string()) continue;
        ChartTrack& track = charts[x["chart"].get<std::string>()];
        track.entered = x.value("to", "");
        track.entered_where = x.value("where", "");
        track.entered_from = x.value("from", "");
      }
    }
    if (auto st = r.find("states"); st != r.end() && st->is_array()) {
      for (const json& s : *st) {
        if (!s.is_string()) continue;
        const std::string text = s.get<std::string>();
        const std::size_t colon = text.find(": ");
        if (colon == std::string::npos) continue;
        const std::string chart = text.substr(0, colon), state = text.substr(colon + 2);
        ChartTrack& track = charts[chart];
        const bool logged = track.entered == state;
        const std::string where = logged ? track.entered_where : "";
        const std::string via = logged ? track.entered_from : "";
        if (track.name.empty()) {
          track.name = chart;
          track.state = state;
          track.since = t;
          track.where = where;
          track.via = via;
          chart_order.push_back(chart);
        } else if (track.state != state) {
          track.segments.push_back(segment(track, t));
          track.from = track.state;
          track.state = state;
          track.since = t;
          track.where = where;
          track.via = via;
        }
      }
    }
    if (k % frame_step == 0 || k + 1 == records) {
      replay_t.push_back(shorten(t));
      json jq = json::array();
      for (double v : q) jq.push_back(shorten(v));
      replay_q.push_back(std::move(jq));
      json jo = json::array();
      for (double v : numbers(r, "objects")) jo.push_back(shorten(v));
      replay_oq.push_back(std::move(jo));
      replay_grasp.push_back(grasp);
    }
    last_time = t;
    ++k;
    if (++in_bucket == per || k == records) {
      for (auto* group : {&q_rel, &qdot_rel, &task_err, &task_rot, &levels}) {
        for (Envelope& e : *group) e.close();
      }
      clamps.close();
      in_bucket = 0;
    }
  }

  json data;
  data["model"] = header["model"];
  data["scene"] = header["scene"];
  data["joints"] = header["joints"];
  data["object_joints"] = header.value("object_joints", json::object());
  data["tasks"] = json::array();
  for (const json& t : header["tasks"]) {
    json task = {{"name", t.value("name", "")}, {"feature", t.value("feature", false)},
                 {"priority", t.value("priority", 0)}};
    if (task["feature"].get<bool>()) {
      task["o1"] = frame_ref(t, "o1");
      task["o2"] = frame_ref(t, "o2");
    }
    data["tasks"].push_back(task);
  }
  json outcome_out;
  if (outcome.is_object()) {
    outcome_out = {{"completed", outcome.value("completed", false)},
                   {"stopped_by_duration", outcome.value("duration_elapsed", false)},
                   {"final_state", outcome.value("final_state", "")},
                   {"time", outcome.value("time", last_time)},
                   {"cycles", outcome.value("cycles", k)}};
    std::vector<std::string> lines;
    std::istringstream s(outcome.value("summary", ""));
    for (std::string l; std::getline(s, l);) lines.push_back(l);
    outcome_out["summary"] = lines;
  } else {
    // A log cut short (the run was killed): say what the last record shows.
    const auto app = charts.find("application");
    outcome_out = {{"completed", false}, {"stopped_by_duration", false},
                   {"final_state", app != charts.end() ? app->second.state : "unknown"},
                   {"time", last_time}, {"cycles", k},
                   {"summary", {"the log has no outcome line: the run did not end normally"}}};
  }
  outcome_out["period"] = header.value("period", 0.0);
  data["outcome"] = outcome_out;

  json series;
  series["t"] = json::array();
  for (double t : bucket_t) series["t"].push_back(shorten(t));
  json qr = {{"min", json::array()}, {"max", json::array()}};
  json vr = qr;
  for (std::size_t j = 0; j < n; ++j) {
    json a = q_rel[j].to_json(true), b = qdot_rel[j].to_json(true);
    qr["min"].push_back(a["min"]);
    qr["max"].push_back(a["max"]);
    vr["min"].push_back(b["min"]);
    vr["max"].push_back(b["max"]);
  }
  series["q_rel"] = qr;
  series["qdot_rel"] = vr;
  series["tasks"] = json::object();
  for (std::size_t i = 0; i < nt; ++i) {
    series["tasks"][task_names[i]] = {{"error", task_err[i].to_json(false)},
                                      {"orientation", task_rot[i].to_json(false)},
                                      {"enabled_at_end", static_cast<bool>(enabled_at_end[i])}};
  }
  series["clamps"] = clamps.to_json(false);
  series["solver"] = {{"levels", json::array()}};
  for (std::size_t l = 0; l < levels.size(); ++l) {
    json lv = levels[l].to_json(false);
    if (l < level_status.size() && level_status[l].cycles > 0) {
      lv["not_ok"] = {{"cycles", level_status[l].cycles},
                      {"first_time", shorten(level_status[l].first_time)},
                      {"first", level_status[l].first}};
    }
    series["solver"]["levels"].push_back(std::move(lv));
  }
  data["series"] = series;
  data["replay"] = {{"t", replay_t}, {"q", replay_q}, {"object_q", replay_oq}, {"grasp", replay_grasp}};

  json chart_list = json::array();
  const json where = header.value("transitions", json::object());
  for (const std::string& name : chart_order) {
    ChartTrack& track = charts[name];
    track.segments.push_back(
        segment(track, std::max(last_time, outcome_out.value("time", last_time))));
    for (json& s : track.segments) {
      const std::string key = name + ":" + s.value("from", "") + "->" + s.value("state", "");
      if (!s.contains("where") && where.contains(key)) s["where"] = where[key];
    }
    json c = {{"name", name}, {"segments", track.segments}, {"events", json::array()}};
    chart_list.push_back(c);
  }
  if (!events.empty()) chart_list.push_back({{"name", "events"}, {"segments", json::array()}, {"events", events}});
  data["charts"] = chart_list;

  std::ofstream out(html_path, std::ios::binary | std::ios::trunc);
  if (!out) {
    diags.error("", "cannot write the report " + html_path);
    return false;
  }
  const std::string title = header["model"].value("name", "itasc run");
  out << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
      << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
      << "<title>" << html_escape(title) << " — itasc report</title>\n</head>\n<body>\n"
      << "<div id=\"app\"></div>\n<script id=\"itasc-data\" type=\"application/json\">"
      << script_safe(data.dump(-1, ' ', false, json::error_handler_t::replace))
      << "</script>\n<script>" << viewer_bundle() << "</script>\n</body></html>\n";
  out.close();
  if (!out) {
    diags.error("", "writing the report " + html_path + " failed (disk full?)");
    return false;
  }
  return true;
}

}  // namespace itasc::report
