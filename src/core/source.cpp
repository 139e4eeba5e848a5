#include "itasc/core/source.hpp"

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <system_error>

#include "itasc/core/files.hpp"

namespace itasc {

std::optional<std::string> read_file(const std::string& path) {
  FileText t = read_text_file(path);
  if (!t.ok()) return std::nullopt;
  return std::move(t.text);
}

std::optional<std::string> source_line(const std::string& path, int line) {
  if (line <= 0) return std::nullopt;
  const std::shared_ptr<const std::string> text = remembered_text(path);
  if (!text) return std::nullopt;
  std::size_t begin = 0;
  for (int i = 1; i < line; ++i) {
    begin = text->find('\n', begin);
    if (begin == std::string::npos) return std::nullopt;
    ++begin;
  }
  if (begin >= text->size()) return std::nullopt;
  std::size_t end = text->find('\n', begin);
  if (end == std::string::npos) end = text->size();
  std::string out = text->substr(begin, end - begin);
  if (!out.empty() && out.back() == '\r') out.pop_back();
  return out;
}

std::string parent_dir(std::string_view path) {
  const auto slash = path.rfind('/');
  if (slash == std::string_view::npos) return "";
  if (slash == 0) return "/";
  return std::string(path.substr(0, slash));
}

std::optional<std::string> resolve_file_uri(std::string_view uri, std::string_view base_dir) {
  constexpr std::string_view scheme = "file://";
  if (uri.substr(0, scheme.size()) != scheme) return std::nullopt;
  std::string_view rest = uri.substr(scheme.size());
  if (!rest.empty() && rest.front() == '/') return std::string(rest);
  if (base_dir.empty()) return std::string(rest);
  std::string out(base_dir);
  if (out.back() != '/') out += '/';
  out += rest;
  return out;
}

namespace {

// A folder holds the data when it has the statechart library every application loads.
bool holds_data(const std::filesystem::path& dir) {
  std::error_code ec;
  return std::filesystem::is_regular_file(dir / "fsm" / "lifecycle.lua", ec);
}

std::string find_data_dir() {
  namespace fs = std::filesystem;
  if (const char* env = std::getenv("ITASC_DATA_DIR"); env != nullptr && *env != '\0') return env;
  // <prefix>/bin/itasc -> <prefix>/share/itasc; the build tree mirrors that layout
  // (<build>/share/itasc, see the top CMakeLists.txt) for the binaries and tests built in it.
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    fs::path dir = exe.parent_path();
    for (int up = 0; up < 4 && !dir.empty(); ++up, dir = dir.parent_path()) {
      if (holds_data(dir / "share" / "itasc")) return (dir / "share" / "itasc").string();
      if (dir == dir.root_path()) break;
    }
  }
  // A program of the user's, linked against an installed itasc, elsewhere on the disk.
  return ITASC_INSTALL_DATA_DIR;
}

}  // namespace

std::string data_dir() {
  // Once per process: the environment and the executable do not change while it runs.
  static const std::string dir = find_data_dir();
  return dir;
}

}  // namespace itasc
