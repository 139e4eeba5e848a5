#include "itasc/core/diagnostic.hpp"

#include <algorithm>
#include <ostream>

#include "itasc/core/source.hpp"

namespace itasc {

std::string_view severity_tag(Severity s) {
  switch (s) {
    case Severity::Error: return "err";
    case Severity::Warning: return "warn";
    case Severity::Info: return "inf";
  }
  return "err";
}

void Diagnostics::error(std::string path, std::string message, SourceRegion where,
                        std::string help) {
  add({Severity::Error, std::move(path), std::move(message), std::move(where), std::move(help)});
}
void Diagnostics::warning(std::string path, std::string message, SourceRegion where,
                          std::string help) {
  add({Severity::Warning, std::move(path), std::move(message), std::move(where), std::move(help)});
}
void Diagnostics::info(std::string path, std::string message, SourceRegion where,
                       std::string help) {
  add({Severity::Info, std::move(path), std::move(message), std::move(where), std::move(help)});
}
void Diagnostics::append(const Diagnostics& other) {
  items_.insert(items_.end(), other.items_.begin(), other.items_.end());
}
std::size_t Diagnostics::count(Severity s) const {
  return static_cast<std::size_t>(
      std::count_if(items_.begin(), items_.end(), [s](const Diagnostic& d) { return d.severity == s; }));
}

std::string format_line(const Diagnostic& d) {
  std::string out;
  if (d.where.known()) {
    out += d.where.file;
    if (d.where.line > 0) out += ":" + std::to_string(d.where.line);
    out += ": ";
  }
  out += severity_tag(d.severity);
  out += "@ ";
  out += d.path;
  out += ": ";
  out += d.message;
  return out;
}

void render_text(std::ostream& out, const Diagnostics& ds, const RenderOptions& options) {
  for (const Diagnostic& d : ds.items()) {
    out << format_line(d) << '\n';
    if (options.show_source && d.where.known() && d.where.line > 0) {
      if (auto text = source_line(d.where.file, d.where.line)) {
        const std::string num = std::to_string(d.where.line);
        out << "  " << num << " | " << *text << '\n';
        if (d.where.column > 0) {
          out << "  " << std::string(num.size(), ' ') << " | "
              << std::string(static_cast<std::size_t>(d.where.column - 1), ' ') << "^\n";
        }
      }
    }
    if (!d.help.empty()) out << "  help: " << d.help << '\n';
  }
}

std::string json_escape(std::string_view s) {
  std::string out;
  out.reserve(s.size() + 2);
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          static const char* hex = "0123456789abcdef";
          out += "\\u00";
          out += hex[(c >> 4) & 0xf];
          out += hex[c & 0xf];
        } else {
          out += c;
        }
    }
  }
  return out;
}

void render_json(std::ostream& out, const Diagnostics& ds) {
  out << "{\"diagnostics\":[";
  bool first = true;
  for (const Diagnostic& d : ds.items()) {
    if (!first) out << ',';
    first = false;
    out << "\n  {\"severity\":\"" << severity_tag(d.severity) << "\",\"path\":\""
        << json_escape(d.path) << "\",\"message\":\"" << json_escape(d.message) << "\",\"file\":";
    if (d.where.known()) out << '"' << json_escape(d.where.file) << '"';
    else out << "null";
    out << ",\"line\":";
    if (d.where.line > 0) out << d.where.line; else out << "null";
    out << ",\"column\":";
    if (d.where.column > 0) out << d.where.column; else out << "null";
    out << ",\"help\":";
    if (!d.help.empty()) out << '"' << json_escape(d.help) << '"'; else out << "null";
    out << '}';
  }
  out << (ds.empty() ? "" : "\n") << "],\"errors\":" << ds.count(Severity::Error)
      << ",\"warnings\":" << ds.count(Severity::Warning) << "}\n";
}

}  // namespace itasc
