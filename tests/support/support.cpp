#include "support.hpp"

#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

namespace itasc::testing {
namespace fs = std::filesystem;

namespace {

// Runs before main: the tests' relative model paths and the goldens' file names are relative to
// the repository root, and the CLI tests need the binary without ctest's environment.
const bool g_started_in_source_dir = [] {
  fs::current_path(ITASC_TEST_SOURCE_DIR);
  setenv("ITASC_BINARY", ITASC_TEST_BINARY, /*overwrite=*/0);
  return true;
}();

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

// A recipe edit is one line: `\n` in its text or replacement stands for a line break.
std::string unescape_newlines(std::string s) {
  for (auto at = s.find("\\n"); at != std::string::npos; at = s.find("\\n", at + 1)) {
    s.replace(at, 2, "\n");
  }
  return s;
}

}  // namespace

std::string rendered(const Diagnostics& diags) {
  std::ostringstream out;
  out << "\n";
  render_text(out, diags);
  return out.str();
}

const std::string& source_dir() {
  static const std::string dir = ITASC_TEST_SOURCE_DIR;
  return dir;
}

std::string source_path(const std::string& relative) {
  return (fs::path(source_dir()) / relative).string();
}

const std::string& itasc_binary() {
  static const std::string bin = [] {
    const char* env = std::getenv("ITASC_BINARY");
    return std::string(env != nullptr && *env != '\0' ? env : ITASC_TEST_BINARY);
  }();
  return bin;
}

ModelCopy::ModelCopy(const std::string& from, const std::string& tag, const std::string& subdir) {
  root_ = fs::temp_directory_path() / ("itasc_" + std::to_string(getpid()) + "_" + tag);
  dir_ = subdir.empty() ? root_ : root_ / subdir;
  fs::remove_all(root_);
  fs::create_directories(dir_);
  const fs::path src = fs::path(from).is_absolute() ? fs::path(from) : fs::path(source_path(from));
  fs::copy(src, dir_, fs::copy_options::recursive);
}

ModelCopy::~ModelCopy() {
  std::error_code ec;
  fs::remove_all(root_, ec);
}

int ModelCopy::replace(const std::string& file, const std::string& from, const std::string& to) {
  if (from.empty()) return 0;
  std::string text = slurp(dir_ / file);
  int n = 0;
  for (auto at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size())) {
    text.replace(at, from.size(), to);
    ++n;
  }
  if (n > 0) std::ofstream(dir_ / file, std::ios::binary) << text;
  return n;
}

bool ModelCopy::rename(const std::string& from, const std::string& to) {
  std::error_code ec;
  fs::rename(dir_ / from, dir_ / to, ec);
  return !ec;
}

std::string ModelCopy::apply(const std::string& recipe) {
  std::istringstream in(recipe);
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const std::string where = "recipe line " + std::to_string(number) + ": ";
    line = trim(line);
    if (line.empty() || line[0] == '#') continue;
    if (line.rfind("rename ", 0) == 0) {
      std::istringstream words(line.substr(7));
      std::string a, b;
      if (!(words >> a >> b)) return where + "expected 'rename <file> <new name>'";
      if (!rename(a, b)) return where + "no file " + a + " to rename";
      continue;
    }
    const auto bar1 = line.find('|');
    const auto bar2 = bar1 == std::string::npos ? bar1 : line.find('|', bar1 + 1);
    if (bar2 == std::string::npos) return where + "expected '<file> | <text> | <replacement>'";
    const std::string file = trim(line.substr(0, bar1));
    const std::string text = unescape_newlines(trim(line.substr(bar1 + 1, bar2 - bar1 - 1)));
    const std::string replacement = unescape_newlines(trim(line.substr(bar2 + 1)));
    if (replace(file, text, replacement) == 0) return where + "no '" + text + "' in " + file;
  }
  return "";
}

}  // namespace itasc::testing
