// Diagnostics: the one type every layer reports problems with, from the model loader to the
// statechart checker. Rendered in the paper's form (`err@ app.itasc.tasks[1]: ...`) with the
// source location in front, or as JSON for editors and scripts.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

namespace itasc {

// Where something was written. line/column are 1-based; 0 means unknown.
struct SourceRegion {
  std::string file;
  int line = 0;
  int column = 0;

  bool known() const { return !file.empty(); }
};

enum class Severity : std::uint8_t { Error, Warning, Info };

// The paper's level prefixes: err, warn, inf.
std::string_view severity_tag(Severity s);

struct Diagnostic {
  Severity severity = Severity::Error;
  std::string path;     // model path, e.g. "app.itasc.tasks[1].ame"; may be empty (paper: "err@ :")
  std::string message;  // e.g. "illegal field 'ame' in sealed dict (value: pull_drawer_handle)"
  SourceRegion where;
  std::string help;     // e.g. "did you mean 'name'?"; empty when there is nothing to suggest
};

// All diagnostics of one run, in the order they were found.
class Diagnostics {
 public:
  void add(Diagnostic d) { items_.push_back(std::move(d)); }
  void error(std::string path, std::string message, SourceRegion where = {}, std::string help = {});
  void warning(std::string path, std::string message, SourceRegion where = {},
               std::string help = {});
  void info(std::string path, std::string message, SourceRegion where = {}, std::string help = {});
  void append(const Diagnostics& other);

  const std::vector<Diagnostic>& items() const { return items_; }
  std::size_t size() const { return items_.size(); }
  bool empty() const { return items_.empty(); }
  std::size_t count(Severity s) const;
  bool has_errors() const { return count(Severity::Error) > 0; }

 private:
  std::vector<Diagnostic> items_;
};

// `s` safe for a terminal: control characters (C0, DEL, C1), bidirectional overrides and bytes
// that are no UTF-8 become visible escapes ("\x1b", "\u{202e}"), so text from a model can
// neither drive the terminal nor hide what it shows. Applied to every part of a diagnostic.
std::string terminal_escape(std::string_view s);

// The paper's one-line form with the location in front (each part terminal_escape'd):
//   "examples/02_open_drawer/tasks.lua:4: err@ app.itasc.tasks[1].ame: illegal field ..."
std::string format_line(const Diagnostic& d);

struct RenderOptions {
  bool show_source = true;  // quote the offending line under the message (rustc style)
};

// Text for a terminal: the one-line form, then the quoted source line (only of a file the tool
// read, cut to 160 columns around the caret), then "help: ...".
void render_text(std::ostream& out, const Diagnostics& ds, const RenderOptions& options = {});

// A JSON document {"diagnostics":[{severity, path, message, file, line, column, help}], "errors":N,
// "warnings":N}.
void render_json(std::ostream& out, const Diagnostics& ds);

// JSON string escaping, shared by every JSON writer of the project. The result is valid UTF-8
// whatever the input: bytes that are no UTF-8 become U+FFFD.
std::string json_escape(std::string_view s);

}  // namespace itasc
