#include "itasc/core/source.hpp"

#include <cstdlib>
#include <memory>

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

std::string data_dir() {
  if (const char* home = std::getenv("ITASC_HOME"); home != nullptr && *home != '\0') return home;
  return ITASC_SOURCE_DIR;
}

}  // namespace itasc
