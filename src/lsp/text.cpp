#include "text.hpp"

#include <algorithm>
#include <cctype>

namespace itasc::lsp {

namespace {

bool ident_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_'; }

// Length of a long bracket opening at `i` ("[[", "[=[", ...), 0 when there is none.
std::size_t long_open(std::string_view t, std::size_t i, std::size_t& level) {
  if (i >= t.size() || t[i] != '[') return 0;
  std::size_t j = i + 1;
  level = 0;
  while (j < t.size() && t[j] == '=') ++j, ++level;
  return j < t.size() && t[j] == '[' ? j - i + 1 : 0;
}

std::size_t long_close(std::string_view t, std::size_t from, std::size_t level) {
  std::string close = "]" + std::string(level, '=') + "]";
  const std::size_t p = t.find(close, from);
  return p == std::string_view::npos ? t.size() : p + close.size();
}

// The identifier (possibly dotted: rfsm.state) ending just before `i`, skipping spaces.
std::string ident_before(std::string_view t, std::size_t i) {
  while (i > 0 && (t[i - 1] == ' ' || t[i - 1] == '\t')) --i;
  std::size_t b = i;
  while (b > 0 && (ident_char(t[b - 1]) || t[b - 1] == '.')) --b;
  return std::string(t.substr(b, i - b));
}

// The field key of `key = ` ending just before `i` (after skipping spaces and the '=').
std::string key_before(std::string_view t, std::size_t i) {
  while (i > 0 && std::isspace(static_cast<unsigned char>(t[i - 1])) != 0) --i;
  if (i == 0 || t[i - 1] != '=') return "";
  --i;
  if (i > 0 && (t[i - 1] == '=' || t[i - 1] == '~' || t[i - 1] == '<' || t[i - 1] == '>'))
    return "";
  while (i > 0 && (t[i - 1] == ' ' || t[i - 1] == '\t')) --i;
  std::size_t b = i;
  while (b > 0 && ident_char(t[b - 1])) --b;
  if (b == i || std::isdigit(static_cast<unsigned char>(t[b])) != 0) return "";
  return std::string(t.substr(b, i - b));
}

// Walks the text up to `stop`, keeping the open tables; reports strings and comments.
struct Scanner {
  std::string_view t;
  std::vector<OpenTable> tables;
  bool in_string = false, in_comment = false;
  std::size_t string_start = 0;
  std::vector<NamedEntity>* named = nullptr;  // collect `name = "x"` when set
  std::vector<std::size_t> named_index;       // per open table: index into *named, or npos

  void run(std::size_t stop) {
    std::size_t i = 0;
    const std::size_t n = std::min(stop, t.size());
    while (i < n) {
      const char c = t[i];
      if (c == '-' && i + 1 < t.size() && t[i + 1] == '-') {
        std::size_t level = 0;
        const std::size_t lo = long_open(t, i + 2, level);
        const std::size_t end =
            lo > 0 ? long_close(t, i + 2 + lo, level) : std::min(t.find('\n', i), t.size());
        if (end > stop) {
          in_comment = true;
          return;
        }
        i = end;
        continue;
      }
      if (c == '"' || c == '\'') {
        std::size_t j = i + 1;
        while (j < t.size() && t[j] != c && t[j] != '\n') j += t[j] == '\\' ? 2 : 1;
        if (j >= stop) {
          in_string = true;
          string_start = i + 1;
          return;
        }
        if (named != nullptr && !tables.empty() && key_before(t, i) == "name" &&
            !tables.back().ctor.empty() && named_index.back() == std::string::npos) {
          named->push_back({tables.back().ctor, std::string(t.substr(i + 1, j - i - 1)), i + 1,
                            t.size(), tables.back().offset});
          named_index.back() = named->size() - 1;
        }
        i = j + 1;
        continue;
      }
      std::size_t level = 0;
      if (const std::size_t lo = long_open(t, i, level); lo > 0) {
        const std::size_t end = long_close(t, i + lo, level);
        if (end > stop) {
          in_string = true;
          string_start = i + lo;
          return;
        }
        i = end;
        continue;
      }
      if (c == '{') {
        OpenTable o;
        o.offset = i;
        const std::string before = ident_before(t, i);
        // `Task{`, `Task {`, but not `x = {` (key) nor `, {` (array entry).
        if (!before.empty() && std::isdigit(static_cast<unsigned char>(before[0])) == 0) {
          o.ctor = before;
          std::size_t b = i;
          while (b > 0 && (t[b - 1] == ' ' || t[b - 1] == '\t')) --b;
          b -= before.size();
          o.key = key_before(t, b);
          if (named != nullptr) o.offset = b;
        } else {
          o.key = key_before(t, i);
        }
        tables.push_back(o);
        named_index.push_back(std::string::npos);
        ++i;
        continue;
      }
      if (c == '}') {
        if (!tables.empty()) {
          if (named != nullptr && named_index.back() != std::string::npos) {
            (*named)[named_index.back()].end = i + 1;
          }
          tables.pop_back();
          named_index.pop_back();
        }
        ++i;
        continue;
      }
      ++i;
    }
  }
};

}  // namespace

std::size_t offset_of(std::string_view text, Position p) {
  std::size_t off = 0;
  for (int l = 0; l < p.line && off < text.size(); ++l) {
    const std::size_t nl = text.find('\n', off);
    if (nl == std::string_view::npos) return text.size();
    off = nl + 1;
  }
  const std::size_t eol = std::min(text.find('\n', off), text.size());
  return std::min(off + static_cast<std::size_t>(std::max(p.character, 0)), eol);
}

Position position_of(std::string_view text, std::size_t offset) {
  Position p;
  offset = std::min(offset, text.size());
  for (std::size_t i = 0; i < offset; ++i) {
    if (text[i] == '\n') {
      ++p.line;
      p.character = 0;
    } else {
      ++p.character;
    }
  }
  return p;
}

std::string Context::ctor() const {
  for (auto it = tables.rbegin(); it != tables.rend(); ++it) {
    if (!it->ctor.empty()) return it->ctor;
    // A plain table that is a field's value ({...} for config) belongs to no constructor.
    if (!it->key.empty()) return "";
  }
  return "";
}

Context context_at(std::string_view text, std::size_t offset) {
  Scanner s;
  s.t = text;
  s.run(offset);
  Context c;
  c.tables = std::move(s.tables);
  c.in_string = s.in_string;
  c.in_comment = s.in_comment;
  if (c.in_string) {
    c.string_start = s.string_start;
    c.string_prefix = std::string(text.substr(s.string_start, offset - s.string_start));
    c.key = key_before(text, s.string_start - 1);
  } else {
    std::size_t b = std::min(offset, text.size());
    while (b > 0 && ident_char(text[b - 1])) --b;
    c.word = std::string(text.substr(b, offset - b));
    c.key = key_before(text, b);
  }
  return c;
}

std::vector<NamedEntity> named_entities(std::string_view text) {
  std::vector<NamedEntity> out;
  Scanner s;
  s.t = text;
  s.named = &out;
  s.run(text.size());
  return out;
}

Token token_at(std::string_view text, std::size_t offset) {
  Token tok;
  const Context c = context_at(text, offset);
  if (c.in_string) {
    const char q = text[c.string_start - 1];
    std::size_t e = offset;
    while (e < text.size() && text[e] != q && text[e] != '\n') ++e;
    tok.text = std::string(text.substr(c.string_start, e - c.string_start));
    tok.begin = c.string_start;
    tok.end = e;
    tok.quoted = true;
    return tok;
  }
  std::size_t b = std::min(offset, text.size()), e = b;
  while (b > 0 && ident_char(text[b - 1])) --b;
  while (e < text.size() && ident_char(text[e])) ++e;
  tok.text = std::string(text.substr(b, e - b));
  tok.begin = b;
  tok.end = e;
  return tok;
}

Range token_range(std::string_view text, int line, int column) {
  Range r;
  const int l = std::max(line - 1, 0);
  std::size_t bol = offset_of(text, {l, 0});
  const std::size_t eol = std::min(text.find('\n', bol), text.size());
  if (column <= 0) {
    std::size_t b = bol;
    while (b < eol && std::isspace(static_cast<unsigned char>(text[b])) != 0) ++b;
    r.start = position_of(text, b);
    r.end = position_of(text, eol);
    return r;
  }
  std::size_t b = std::min(bol + static_cast<std::size_t>(column - 1), eol);
  std::size_t e = b;
  if (b < eol && (text[b] == '"' || text[b] == '\'')) {
    const char q = text[b];
    e = b + 1;
    while (e < eol && text[e] != q) e += text[e] == '\\' ? 2 : 1;
    e = std::min(e + 1, eol);
  } else {
    while (e < eol && (ident_char(text[e]) || text[e] == '.' || text[e] == ':')) ++e;
    if (e == b) e = std::min(b + 1, eol);
  }
  r.start = position_of(text, b);
  r.end = position_of(text, e);
  return r;
}

}  // namespace itasc::lsp
