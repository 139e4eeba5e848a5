#include "itasc/core/diagnostic.hpp"

#include <algorithm>
#include <cstdio>
#include <ostream>
#include <utility>
#include <vector>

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

namespace {

// One UTF-8 sequence at s[i]: its code point and length, or length 0 when invalid (a stray
// continuation byte, an overlong form, a surrogate, beyond U+10FFFF, cut short).
std::size_t utf8_at(std::string_view s, std::size_t i, char32_t* cp) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[i + k]); };
  const unsigned char c = b(0);
  if (c < 0x80) {
    *cp = c;
    return 1;
  }
  std::size_t len = 0;
  char32_t v = 0;
  if (c >= 0xC2 && c <= 0xDF) {
    len = 2;
    v = c & 0x1F;
  } else if (c >= 0xE0 && c <= 0xEF) {
    len = 3;
    v = c & 0x0F;
  } else if (c >= 0xF0 && c <= 0xF4) {
    len = 4;
    v = c & 0x07;
  } else {
    return 0;
  }
  if (i + len > s.size()) return 0;
  for (std::size_t k = 1; k < len; ++k) {
    if ((b(k) & 0xC0) != 0x80) return 0;
    v = (v << 6) | (b(k) & 0x3F);
  }
  if ((len == 3 && v < 0x800) || (len == 4 && (v < 0x10000 || v > 0x10FFFF)) ||
      (v >= 0xD800 && v <= 0xDFFF)) {
    return 0;
  }
  *cp = v;
  return len;
}

// Characters a terminal acts on or that reorder what it shows (C1 controls, bidirectional
// overrides and isolates, line separators): shown as escapes, never passed through.
bool invisible_control(char32_t cp) {
  return (cp >= 0x80 && cp <= 0x9F) || (cp >= 0x202A && cp <= 0x202E) ||
         (cp >= 0x2066 && cp <= 0x2069) || cp == 0x2028 || cp == 0x2029 || cp == 0x200E ||
         cp == 0x200F || cp == 0x061C || cp == 0xFEFF;
}

struct Unit {
  std::size_t byte;  // where it starts in the input
  std::string text;  // what is shown
};

// The input as shown on a terminal, one unit per character. In a quoted line a tab is one
// space (so the caret's column holds); in a message it is "\t".
std::vector<Unit> terminal_units(std::string_view s, bool quoted_line) {
  std::vector<Unit> out;
  out.reserve(s.size());
  char buf[16];
  for (std::size_t i = 0; i < s.size();) {
    char32_t cp = 0;
    const std::size_t len = utf8_at(s, i, &cp);
    if (len == 0) {
      std::snprintf(buf, sizeof buf, "\\x%02x", static_cast<unsigned char>(s[i]));
      out.push_back({i, buf});
      ++i;
      continue;
    }
    if (cp < 0x20 || cp == 0x7F) {
      if (cp == '\t')
        out.push_back({i, quoted_line ? " " : "\\t"});
      else if (cp == '\n')
        out.push_back({i, "\\n"});
      else if (cp == '\r')
        out.push_back({i, "\\r"});
      else {
        std::snprintf(buf, sizeof buf, "\\x%02x", static_cast<unsigned>(cp));
        out.push_back({i, buf});
      }
    } else if (invisible_control(cp)) {
      std::snprintf(buf, sizeof buf, "\\u{%04x}", static_cast<unsigned>(cp));
      out.push_back({i, buf});
    } else {
      out.push_back({i, std::string(s.substr(i, len))});
    }
    i += len;
  }
  return out;
}

std::size_t width(const Unit& u) {
  // A code point takes one column (wide characters aside); an escape its characters.
  return u.text.size() == 1 || static_cast<unsigned char>(u.text[0]) >= 0x80 ? 1 : u.text.size();
}

constexpr std::size_t kQuoteWidth = 160;  // columns of a quoted source line

}  // namespace

std::string terminal_escape(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (const Unit& u : terminal_units(s, false)) out += u.text;
  return out;
}

std::string format_line(const Diagnostic& d) {
  std::string out;
  if (d.where.known()) {
    out += terminal_escape(d.where.file);
    if (d.where.line > 0) out += ":" + std::to_string(d.where.line);
    out += ": ";
  }
  out += severity_tag(d.severity);
  out += "@ ";
  out += terminal_escape(d.path);
  out += ": ";
  out += terminal_escape(d.message);
  return out;
}

namespace {

// The quoted line, cut to kQuoteWidth columns around the caret, and the caret's column (0 for
// none).
std::pair<std::string, std::size_t> quote(std::string_view line, int column) {
  const std::vector<Unit> units = terminal_units(line, true);
  std::size_t caret_unit = units.size();
  if (column > 0) {
    caret_unit = 0;
    while (caret_unit < units.size() &&
           units[caret_unit].byte < static_cast<std::size_t>(column - 1)) {
      ++caret_unit;
    }
  }
  std::size_t total = 0;
  for (const Unit& u : units) total += width(u);
  std::size_t first = 0;
  if (total > kQuoteWidth && column > 0) {
    // Keep the caret in view, a third of the way in.
    std::size_t before = 0;
    for (std::size_t k = 0; k < caret_unit; ++k) before += width(units[k]);
    if (before > kQuoteWidth * 2 / 3) {
      std::size_t skip = before - kQuoteWidth / 3;
      while (first < units.size() && skip > 0) {
        skip -= std::min(skip, width(units[first]));
        ++first;
      }
    }
  }
  std::string text = first > 0 ? "..." : "";
  std::size_t used = text.size(), caret = 0;
  std::size_t k = first;
  for (; k < units.size(); ++k) {
    if (used + width(units[k]) > kQuoteWidth + (first > 0 ? 3 : 0)) break;
    if (k == caret_unit) caret = used + 1;
    text += units[k].text;
    used += width(units[k]);
  }
  if (k < units.size()) text += "...";
  if (column > 0 && caret == 0 && caret_unit >= k) caret = used + 1;  // at or past the end
  return {text, column > 0 ? caret : 0};
}

}  // namespace

void render_text(std::ostream& out, const Diagnostics& ds, const RenderOptions& options) {
  for (const Diagnostic& d : ds.items()) {
    out << format_line(d) << '\n';
    if (options.show_source && d.where.known() && d.where.line > 0) {
      // Only the text of a file the tool read itself (itasc/core/files.hpp).
      if (auto text = source_line(d.where.file, d.where.line)) {
        const std::string num = std::to_string(d.where.line);
        const auto [shown, caret] = quote(*text, d.where.column);
        out << "  " << num << " | " << shown << '\n';
        if (caret > 0) {
          out << "  " << std::string(num.size(), ' ') << " | " << std::string(caret - 1, ' ')
              << "^\n";
        }
      }
    }
    if (!d.help.empty()) out << "  help: " << terminal_escape(d.help) << '\n';
  }
}

std::string json_escape(std::string_view s) {
  std::string out;
  out.reserve(s.size() + 2);
  static const char* hex = "0123456789abcdef";
  const auto u = [&](unsigned v) {
    out += "\\u";
    for (int shift = 12; shift >= 0; shift -= 4) out += hex[(v >> shift) & 0xf];
  };
  for (std::size_t i = 0; i < s.size();) {
    char32_t cp = 0;
    const std::size_t len = utf8_at(s, i, &cp);
    if (len == 0) {
      out += "\xEF\xBF\xBD";  // JSON is UTF-8: a byte that is none becomes U+FFFD
      ++i;
      continue;
    }
    switch (cp) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (cp < 0x20 || cp == 0x7F || invisible_control(cp))
          u(static_cast<unsigned>(cp));
        else
          out.append(s.substr(i, len));
    }
    i += len;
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
