#include "itasc/codegen/generate.hpp"

#include <array>
#include <charconv>
#include <filesystem>
#include <fstream>

#include "common.hpp"

namespace itasc::codegen {

namespace {
constexpr std::array<std::string_view, 4> kNames = {"dot", "orocos", "cpp", "ros"};
}  // namespace

std::string_view target_name(Target t) { return kNames[static_cast<std::size_t>(t)]; }

std::optional<Target> parse_target(std::string_view name) {
  for (std::size_t i = 0; i < kNames.size(); ++i) {
    if (kNames[i] == name) return static_cast<Target>(i);
  }
  return std::nullopt;
}

std::span<const std::string_view> target_names() { return kNames; }

const File* Output::find(std::string_view path) const {
  for (const File& f : files) {
    if (f.path == path) return &f;
  }
  return nullptr;
}

std::optional<Output> generate(const model::Model& m, Target target, const Options& options,
                               Diagnostics& diags) {
  std::optional<Deployment> d = read_deployment(m, diags);
  if (!d) return std::nullopt;
  const std::size_t errors = diags.count(Severity::Error);
  Output out;
  switch (target) {
    case Target::Dot:
      out = detail::generate_dot(m, *d, options, diags);
      break;
    case Target::Cpp:
      out = detail::generate_cpp(m, *d, options, diags);
      break;
    case Target::Orocos:
      out = detail::generate_orocos(m, *d, options, diags);
      break;
    case Target::Ros:
      out = detail::generate_ros(m, *d, options, diags);
      break;
  }
  if (diags.count(Severity::Error) > errors) return std::nullopt;
  return out;
}

std::optional<std::string> write_output(const Output& out, const std::string& dir, bool force) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(dir, ec) && !force) {
    return "output folder " + dir + " exists; pass --force to write into it";
  }
  fs::create_directories(dir, ec);
  if (ec) return "cannot create output folder " + dir + ": " + ec.message();
  for (const File& f : out.files) {
    const fs::path p = fs::path(dir) / f.path;
    fs::create_directories(p.parent_path(), ec);
    if (ec) return "cannot create folder " + p.parent_path().string() + ": " + ec.message();
    std::ofstream os(p, std::ios::binary | std::ios::trunc);
    os << f.text;
    if (!os) return "cannot write " + p.string();
    os.close();
    if (f.executable) {
      fs::permissions(p, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                      fs::perm_options::add, ec);
    }
  }
  return std::nullopt;
}

namespace detail {

std::string base_name(std::string_view path) {
  const std::size_t slash = path.find_last_of('/');
  return std::string(slash == std::string_view::npos ? path : path.substr(slash + 1));
}

std::string number(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string identifier(std::string_view s) {
  std::string out(s);
  for (char& c : out) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
    if (!ok) c = '_';
  }
  return out;
}

std::string xml_escape(std::string_view s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace detail
}  // namespace itasc::codegen
