// Reading model files and quoting their lines in diagnostics.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace itasc {

// The whole file, or nullopt when it cannot be read: read_text_file (files.hpp) without the
// reason, so a regular file within kMaxFileBytes only.
std::optional<std::string> read_file(const std::string& path);

// Line `line` (1-based) of `path`, without its newline, as it was when the tool read it
// (read_text_file); nullopt for a line or a file the tool did not read. Diagnostics quote only
// through here, so a model cannot make the tool print a line of a file it merely named.
std::optional<std::string> source_line(const std::string& path, int line);

// Directory part of a path ("" for a bare file name).
std::string parent_dir(std::string_view path);

// `file://name` resolved relative to `base_dir`; nullopt when `uri` is not a file URI.
std::optional<std::string> resolve_file_uri(std::string_view uri, std::string_view base_dir);

// The folder that holds the shipped robots (robots/) and statechart library (fsm/): $ITASC_DATA_DIR
// when set; else share/itasc next to the running executable's folder or one of its parents
// (<prefix>/bin/itasc finds <prefix>/share/itasc; a build tree has the same layout); else the
// install prefix itasc was configured with (<prefix>/share/itasc). Found once per process.
std::string data_dir();

}  // namespace itasc
