// The report generator on hand-made logs: what it keeps of a long series, where it says a log
// is wrong, and that nothing in a model's names can break out of the page's data.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "itasc/report/report.hpp"
#include "support.hpp"

namespace itasc::report {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

fs::path temp(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("itasc_report_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

RunDescription two_joint_run(std::string name = "two_joints") {
  RunDescription run;
  run.name = std::move(name);
  run.file = "app.lua";
  run.joint_names = {"a", "b"};
  run.lower = {-1.0, 0.0};
  run.upper = {1.0, 2.0};
  run.velocity = {0.5, 1.0};
  run.tasks.push_back({"hold", false, 1, "", "", "", ""});
  return run;
}

std::string record(double t, double qa, double qb, double err, const std::string& state) {
  json r = {{"time", t}, {"q", {qa, qb}}, {"qdot", {0.0, 0.0}}, {"objects", json::array()},
            {"tasks", {{"hold", {{"enabled", true}, {"position_error", err}, {"orientation_error", 0.0}}}}},
            {"states", {"application: " + state}}, {"events", ""}, {"clamps", 0}};
  return r.dump();
}

// The page's data block, parsed back.
json data_of(const fs::path& html) {
  std::ifstream in(html);
  std::stringstream s;
  s << in.rdbuf();
  const std::string text = s.str();
  const std::string open = "<script id=\"itasc-data\" type=\"application/json\">";
  const auto b = text.find(open);
  const auto e = text.find("</script>", b);
  EXPECT_NE(b, std::string::npos);
  return json::parse(text.substr(b + open.size(), e - b - open.size()));
}

TEST(Report, DecimationKeepsAOneCycleSpikeAndTheLastSample) {
  Diagnostics diags;
  const fs::path log = temp("spike.jsonl"), html = temp("spike.html");
  {
    std::ofstream out(log);
    out << log_header(two_joint_run(), diags) << '\n';
    for (int k = 0; k < 10000; ++k) {
      const double qa = k == 4321 ? 0.99 : 0.0;  // one cycle near the upper limit
      out << record(k * 0.001, qa, 1.0, k == 777 ? 0.5 : 0.001, k < 5000 ? "root.a" : "root.b") << '\n';
    }
    out << log_outcome({true, false, "root.b", 9.999, 10000, "done"}) << '\n';
  }
  ASSERT_TRUE(write_report(log.string(), html.string(), {.max_points = 100, .max_frames = 50}, diags));
  const json d = data_of(html);
  EXPECT_EQ(d["series"]["t"].size(), 100u);
  double peak_q = 0, peak_err = 0;
  for (const json& v : d["series"]["q_rel"]["max"][0]) peak_q = std::max(peak_q, v.get<double>());
  for (const json& v : d["series"]["tasks"]["hold"]["error"]["max"]) peak_err = std::max(peak_err, v.get<double>());
  EXPECT_NEAR(peak_q, (0.99 + 1.0) / 2.0, 1e-6);  // relative to [lower, upper]
  EXPECT_DOUBLE_EQ(peak_err, 0.5);
  ASSERT_EQ(d["replay"]["t"].size(), 50u);
  EXPECT_NEAR(d["replay"]["t"].back().get<double>(), 9.999, 1e-9);
  const json& segs = d["charts"][0]["segments"];
  ASSERT_EQ(segs.size(), 2u);
  EXPECT_EQ(segs[1]["state"], "root.b");
  EXPECT_EQ(segs[1]["from"], "root.a");
  EXPECT_NEAR(segs[1]["t0"].get<double>(), 5.0, 1e-9);
  EXPECT_TRUE(d["outcome"]["completed"].get<bool>());
}

// A level whose solve was not ok says so, with the first time and status, beside its residual.
TEST(Report, ASolverLevelThatWasNotOkSaysWhenAndWhy) {
  Diagnostics diags;
  const fs::path log = temp("levels.jsonl"), html = temp("levels.html");
  {
    std::ofstream out(log);
    out << log_header(two_joint_run(), diags) << '\n';
    for (int k = 0; k < 1000; ++k) {
      json r = json::parse(record(k * 0.001, 0.0, 1.0, 0.001, "root.a"));
      const bool bad = k >= 300 && k < 310;  // ten cycles in which level 2 is infeasible
      r["solver"] = {{"residual", {0.0, bad ? 0.4 : 0.0}},
                     {"status", {"ok", bad ? "infeasible" : "ok"}}};
      out << r.dump() << '\n';
    }
  }
  ASSERT_TRUE(write_report(log.string(), html.string(), {}, diags));
  const json levels = data_of(html)["series"]["solver"]["levels"];
  ASSERT_EQ(levels.size(), 2u);
  EXPECT_FALSE(levels[0].contains("not_ok"));
  ASSERT_TRUE(levels[1].contains("not_ok")) << levels[1].dump();
  EXPECT_EQ(levels[1]["not_ok"]["cycles"], 10);
  EXPECT_EQ(levels[1]["not_ok"]["first"], "infeasible");
  EXPECT_NEAR(levels[1]["not_ok"]["first_time"].get<double>(), 0.3, 1e-9);
}

TEST(Report, ANameCannotEndTheDataBlock) {
  Diagnostics diags;
  const fs::path log = temp("script.jsonl"), html = temp("script.html");
  {
    std::ofstream out(log);
    out << log_header(two_joint_run("</script><script>alert(1)</script>"), diags) << '\n';
    out << record(0.0, 0.0, 1.0, 0.0, "root.a") << '\n';
  }
  ASSERT_TRUE(write_report(log.string(), html.string(), {}, diags));
  std::ifstream in(html);
  std::stringstream s;
  s << in.rdbuf();
  EXPECT_EQ(s.str().find("</script><script>alert"), std::string::npos);
  EXPECT_EQ(data_of(html)["model"]["name"], "</script><script>alert(1)</script>");
}

TEST(Report, ALogThatIsNotAnItascLogIsSaidWhere) {
  const fs::path log = temp("bad.jsonl"), html = temp("bad.html");
  {
    std::ofstream out(log);
    out << "{\"time\":0}\n";
  }
  Diagnostics diags;
  EXPECT_FALSE(write_report(log.string(), html.string(), {}, diags));
  ASSERT_EQ(diags.size(), 1u);
  EXPECT_EQ(diags.items()[0].where.line, 1);
  EXPECT_EQ(diags.items()[0].message,
            "the first line is not an itasc log header (a log of `itasc run --log FILE.jsonl` "
            "begins with one)");

  {
    std::ofstream out(log);
    Diagnostics d2;
    out << log_header(two_joint_run(), d2) << '\n' << record(0, 0, 1, 0, "root.a") << "\n{not json\n";
  }
  Diagnostics d3;
  EXPECT_FALSE(write_report(log.string(), html.string(), {}, d3));
  ASSERT_EQ(d3.size(), 1u);
  EXPECT_EQ(d3.items()[0].where.line, 3);
  EXPECT_EQ(d3.items()[0].message, "not a JSON object: an itasc log has one record per line");

  {
    std::ofstream out(log);
    Diagnostics d2;
    out << log_header(two_joint_run(), d2) << '\n' << R"({"time":0,"q":[1],"qdot":[0]})" << '\n';
  }
  Diagnostics d4;
  EXPECT_FALSE(write_report(log.string(), html.string(), {}, d4));
  ASSERT_EQ(d4.size(), 1u);
  EXPECT_EQ(d4.items()[0].message,
            "q and qdot of 2 joints expected (the header's), got 1 and 1");
  EXPECT_EQ(d4.items()[0].where.line, 2);
}

// The statechart timeline says where each transition is written: itasc run logs the transition
// taken with its file:line, and that line of the chart's file is the transition.
TEST(Report, EachStateOfTheDrawerRunNamesTheLineOfTheTransitionThatEnteredIt) {
  const fs::path log = temp("drawer.jsonl"), html = temp("drawer.html");
  const std::string cmd = itasc::testing::itasc_binary() + " run --quiet --log " + log.string() +
                          " " + itasc::testing::source_path("examples/02_open_drawer/app.lua") +
                          " > " + temp("drawer.out").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  Diagnostics diags;
  ASSERT_TRUE(write_report(log.string(), html.string(), {}, diags)) << itasc::testing::rendered(diags);
  const json data = data_of(html);
  int named = 0;
  for (const json& chart : data["charts"]) {
    for (const json& seg : chart["segments"]) {
      if (!seg.contains("where")) continue;
      const std::string where = seg["where"];
      const auto colon = where.rfind(':');
      ASSERT_NE(colon, std::string::npos) << where;
      std::ifstream in(where.substr(0, colon));
      ASSERT_TRUE(in) << "the chart file of " << where;
      const int line = std::stoi(where.substr(colon + 1));
      std::string text;
      for (int i = 0; i < line && std::getline(in, text); ++i) {
      }
      EXPECT_NE(text.find("rfsm.transition"), std::string::npos) << where << ": " << text;
      // The example's own charts write one transition per line, naming the state it enters
      // (the shipped lifecycle makes its transitions in a loop: the loop's line is named).
      if (where.find("examples/02_open_drawer/") == std::string::npos) continue;
      const std::string state = seg["state"];
      const std::string leaf = state.substr(state.rfind('.') + 1);
      EXPECT_NE(text.find("tgt = '" + leaf + "'"), std::string::npos)
          << chart["name"] << " entered " << state << " by " << where << ": " << text;
      // A state over within a cycle (grasping) is named as the one the transition left.
      if (leaf == "opening") {
        EXPECT_EQ(seg.value("via", ""), "root.running.grasping") << seg.dump();
      }
      ++named;
    }
  }
  // The drawer's itasc chart: reaching (from initial) and opening (grasping is over within a
  // cycle, so no record shows it).
  EXPECT_GE(named, 2) << data["charts"].dump();
}

}  // namespace
}  // namespace itasc::report
