// Helpers shared by the fuzz targets: a private scratch folder per process, and the multi-file
// input format of the model target.
//
// A model input is several files in one: the first is app.lua, each line "--@@ NAME" starts the
// next file NAME (a Lua comment, so that a plain model file is an input too). The fuzzer can
// thus mutate includes, .cpf files, statecharts and driver files together.
#pragma once

#include <stdlib.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace itasc::fuzz {

// A folder of this process, emptied before every input (the loaders read files).
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    std::string templ = (std::filesystem::temp_directory_path() / "itasc-fuzz-XXXXXX").string();
    if (mkdtemp(templ.data()) == nullptr) abort();
    return std::filesystem::path(templ);
  }();
  return dir;
}

inline void clear_scratch() {
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(scratch_dir(), ec)) {
    std::filesystem::remove_all(e.path(), ec);
  }
}

// Writes `text` as `name` into the scratch folder; returns its path.
inline std::string write_scratch(const std::string& name, std::string_view text) {
  const std::filesystem::path p = scratch_dir() / name;
  std::ofstream out(p, std::ios::binary);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  return p.string();
}

// A file name the splitter accepts: letters, digits, '_', '-', '.', not leading '.', 1-64 chars.
inline bool plain_name(std::string_view n) {
  if (n.empty() || n.size() > 64 || n.front() == '.') return false;
  for (char c : n) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.';
    if (!ok) return false;
  }
  return true;
}

// Splits a multi-file input; the first entry is ("app.lua", ...). Sections with a name the
// splitter does not accept are dropped; a repeated name keeps the last.
inline std::vector<std::pair<std::string, std::string_view>> split_files(std::string_view in) {
  constexpr std::string_view kMark = "\n--@@ ";
  std::vector<std::pair<std::string, std::string_view>> out;
  std::string name = "app.lua";
  std::size_t begin = 0;
  while (true) {
    const std::size_t mark = in.find(kMark, begin);
    const std::size_t end = mark == std::string_view::npos ? in.size() : mark + 1;
    if (!name.empty()) out.emplace_back(name, in.substr(begin, end - begin));
    if (mark == std::string_view::npos) break;
    const std::size_t name_begin = mark + kMark.size();
    std::size_t eol = in.find('\n', name_begin);
    if (eol == std::string_view::npos) eol = in.size();
    const std::string_view n = in.substr(name_begin, eol - name_begin);
    name = plain_name(n) ? std::string(n) : std::string();
    begin = eol == in.size() ? eol : eol + 1;
  }
  return out;
}

}  // namespace itasc::fuzz
