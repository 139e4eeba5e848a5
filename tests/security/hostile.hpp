// Running the real `itasc` as a user would, on hostile models, with a deadline: a test of a hang
// must end even when the hang is back.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace itasc::security {

struct Outcome {
  std::string out, err;
  int status = -1;         // the exit status; -1 when killed or not started
  bool timed_out = false;  // killed at the deadline
  double seconds = 0;      // wall time
  double cpu_seconds = 0;  // of the child: a busy machine stretches wall time, not this
  std::string all() const { return out + err; }
};

// `itasc <args>`, killed after `deadline` seconds.
Outcome itasc(const std::vector<std::string>& args, double deadline = 20);

void write_file(const std::filesystem::path& p, const std::string& text);
// The 1-based line of `file` holding `text` (0 when none).
int line_of(const std::filesystem::path& file, const std::string& text);
// Line `n` of `text` (0-based), without its newline.
std::string line(const std::string& text, std::size_t n);

// What the canary files hold: no output of itasc may ever contain it.
inline constexpr const char* kCanary = "CANARY-7f3a";

}  // namespace itasc::security
