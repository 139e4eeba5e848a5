// The files a model makes the tool open, and how they are opened. A model is code from someone
// else, shared and evaluated as it is typed: every file it names (include, `file://` config,
// statechart and driver references, `urdf` properties) must resolve, symlinks included, inside
// the model's folder or the project's shipped robots/ and fsm/ folders; it must be a regular file
// (never a FIFO, a device, a folder, a /proc or /sys file, which block or never end) of bounded
// size. Only files read through here are ever quoted in a diagnostic (see source_line).
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "itasc/core/diagnostic.hpp"

namespace itasc {

// Model files, includes, .cpf, URDF and statecharts are kilobytes; 16 MiB is far beyond any real
// one and still reads in a blink.
inline constexpr std::size_t kMaxFileBytes = std::size_t{16} << 20;

enum class FileStatus : std::uint8_t {
  Ok,
  Empty,        // "" or "file://"
  ContainsNul,  // a NUL byte would cut the name short at the system call
  Outside,      // resolves (symlinks included) outside every allowed folder
  NotFound,
  NotRegular,  // a folder, FIFO, socket, device, or a /proc or /sys file
  TooLarge,
  Unreadable,  // permissions, I/O error
};

std::string_view file_status_name(FileStatus s);

// The folders a model's file references may resolve into, each canonical (symlinks resolved).
class FileScope {
 public:
  FileScope() = default;
  // The model's folder, the shipped data folder's robots/ and fsm/ (data_dir()).
  static FileScope for_model(std::string_view model_dir);

  void add_root(std::string_view dir);  // "" means the current folder
  // Whether `real` (a canonical path) is one of the roots or below one.
  bool contains(std::string_view real) const;
  const std::vector<std::string>& roots() const { return roots_; }

 private:
  std::vector<std::string> roots_;
};

struct FileRef {
  FileStatus status = FileStatus::Ok;
  std::string path;     // for messages and readers: base_dir joined with the reference, normalised
  std::string message;  // on failure: what is wrong, naming the reference as written
  std::string help;
  bool ok() const { return status == FileStatus::Ok; }
};

// Resolves `ref`, "file://x" or a plain path as a property gives it ("x.urdf", "sub/x.cpf"),
// against `base_dir` (absolute references stand as they are) and confines it to `scope`:
// symlinks resolved, inside a root, an existing regular file within kMaxFileBytes.
FileRef resolve_model_file(std::string_view ref, std::string_view base_dir, const FileScope& scope);

// The same, adding one error (model path `what`, at `where`) on failure.
std::optional<std::string> resolve_model_file(std::string_view ref, std::string_view base_dir,
                                              const FileScope& scope, const std::string& what,
                                              const SourceRegion& where, Diagnostics& diags);

struct FileText {
  FileStatus status = FileStatus::Ok;
  std::string text;
  std::string message;  // on failure, naming the path
  bool ok() const { return status == FileStatus::Ok; }
};

// Reads a regular file of at most `max_bytes`, never blocking (FIFOs, devices, folders, /proc and
// /sys are refused before reading). The text read is remembered: it is what diagnostics quote.
FileText read_text_file(const std::string& path, std::size_t max_bytes = kMaxFileBytes);

// The same, adding one error (model path `what`, at `where`; the file itself when `where` is
// unknown) on failure.
std::optional<std::string> read_model_file(const std::string& path, const std::string& what,
                                           const SourceRegion& where, Diagnostics& diags,
                                           std::size_t max_bytes = kMaxFileBytes);

// An editor's unsaved buffers stand in for their files while one check runs (`itasc lsp`): while
// an OpenBuffers is alive on this thread, read_text_file of a file that has a buffer (keyed by
// its canonical path) returns the buffer's text. The file must still exist and pass every rule
// above: a buffer never opens a path a model could not.
class OpenBuffers {
 public:
  explicit OpenBuffers(const std::map<std::string, std::string>* by_canonical_path);
  ~OpenBuffers();
  OpenBuffers(const OpenBuffers&) = delete;
  OpenBuffers& operator=(const OpenBuffers&) = delete;

 private:
  const std::map<std::string, std::string>* previous_;
};

// The remembered text of a file read by read_text_file (the last read of that path), or null.
// Diagnostics quote only these: never a file a model merely named in a message. The most recent
// files are kept (up to 64 MiB in all).
std::shared_ptr<const std::string> remembered_text(const std::string& path);

}  // namespace itasc
