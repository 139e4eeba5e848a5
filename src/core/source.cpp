#include "itasc/core/source.hpp"

#include <cstdlib>
#include <fstream>
#include <sstream>

namespace itasc {

std::optional<std::string> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return std::nullopt;
  return ss.str();
}

std::optional<std::string> source_line(const std::string& path, int line) {
  if (line <= 0) return std::nullopt;
  std::ifstream in(path);
  if (!in) return std::nullopt;
  std::string text;
  for (int i = 1; std::getline(in, text); ++i) {
    if (i == line) {
      if (!text.empty() && text.back() == '\r') text.pop_back();
      return text;
    }
  }
  return std::nullopt;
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

std::string data_dir() {
  if (const char* home = std::getenv("ITASC_HOME"); home != nullptr && *home != '\0') return home;
  return ITASC_SOURCE_DIR;
}

}  // namespace itasc
