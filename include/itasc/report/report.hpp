// The browser report of a run: one self-contained HTML file (3D replay, plots on one time axis,
// the statecharts over time) made from a JSON-lines log of `itasc run`.
//
// The log's first line is its header (what does not change during the run: the model, the
// scene with each URDF's text, joint limits, tasks and their frames, the statecharts); then one
// record per cycle; the last line may be the run's outcome. `log_header` and `log_outcome` write
// those lines, so the report can be made again later from the log alone.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "itasc/core/diagnostic.hpp"
#include "itasc/runtime/io.hpp"

namespace itasc::report {

// What the header records of a run: filled by the caller from the engine and the model.
struct RunDescription {
  std::string name;  // the application's name
  std::string file;  // the model file
  double period = 0.001;
  std::vector<std::string> joint_names;  // the engine's q order
  std::vector<double> lower, upper, velocity;
  std::vector<std::string> object_joint_names;
  std::vector<runtime::SceneEntity> scene;  // each URDF's text is read into the header
  struct Task {
    std::string name;
    bool feature = false;  // a VKC task between o1 and o2 (else joint space)
    int priority = 0;
    std::string o1_entity, o1_frame, o2_entity, o2_frame;
  };
  std::vector<Task> tasks;
  // "chart:from->to" (fully qualified states) -> "file:line" of the transition.
  std::map<std::string, std::string> transition_source;
};

// The header line (JSON, no newline). A URDF that cannot be read is a diagnostic, and the
// entity is recorded without geometry.
std::string log_header(const RunDescription& run, Diagnostics& diags);

struct Outcome {
  bool completed = false;        // the application reached its final state
  bool duration_elapsed = false; // stopped by --duration before that
  std::string final_state;
  double time = 0.0;
  std::size_t cycles = 0;
  std::string summary;           // the lines `itasc run` printed at the end
};
// The outcome line (JSON, no newline).
std::string log_outcome(const Outcome& outcome);

struct ReportOptions {
  std::size_t max_points = 2000;  // per plotted series: min/max envelopes of this many buckets
  std::size_t max_frames = 3000;  // replay frames (evenly spaced; the last one always kept)
};

// Reads `log_path` (JSON lines) and writes the HTML report to `html_path`. False, with located
// diagnostics (file:line of the log), when the log cannot be read or is not an itasc log.
bool write_report(const std::string& log_path, const std::string& html_path,
                  const ReportOptions& options, Diagnostics& diags);

}  // namespace itasc::report
