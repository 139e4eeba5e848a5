#include "source_map.hpp"

#include <cctype>

namespace itasc::dsl::detail {
namespace {

bool is_name_start(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; }
bool is_name_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

class Lexer {
 public:
  explicit Lexer(const std::string& s) : s_(s) {}

  std::vector<Token> run() {
    std::vector<Token> out;
    while (i_ < s_.size()) {
      const char c = s_[i_];
      if (c == '\n') {
        newline();
        continue;
      }
      if (std::isspace(static_cast<unsigned char>(c))) {
        ++i_;
        continue;
      }
      if (c == '-' && peek(1) == '-') {
        i_ += 2;
        if (peek(0) == '[' && long_bracket_level() >= 0) {
          skip_long_bracket();
        } else {
          while (i_ < s_.size() && s_[i_] != '\n') ++i_;
        }
        continue;
      }
      Token t;
      t.line = line_;
      t.col = static_cast<int>(i_ - line_start_) + 1;
      if (is_name_start(c)) {
        t.kind = Token::Kind::Name;
        const std::size_t b = i_;
        while (i_ < s_.size() && is_name_char(s_[i_])) ++i_;
        t.text = s_.substr(b, i_ - b);
      } else if (std::isdigit(static_cast<unsigned char>(c)) ||
                 (c == '.' && std::isdigit(static_cast<unsigned char>(peek(1))))) {
        t.kind = Token::Kind::Number;
        const std::size_t b = i_;
        while (i_ < s_.size()) {
          const char d = s_[i_];
          if ((d == '+' || d == '-') && i_ > b &&
              (s_[i_ - 1] == 'e' || s_[i_ - 1] == 'E' || s_[i_ - 1] == 'p' || s_[i_ - 1] == 'P')) {
            ++i_;
          } else if (is_name_char(d) || d == '.') {
            ++i_;
          } else {
            break;
          }
        }
        t.text = s_.substr(b, i_ - b);
      } else if (c == '"' || c == '\'') {
        t.kind = Token::Kind::String;
        ++i_;
        while (i_ < s_.size() && s_[i_] != c) {
          if (s_[i_] == '\\' && i_ + 1 < s_.size()) {
            ++i_;
            if (s_[i_] == '\n') {
              newline();
              continue;
            }
          } else if (s_[i_] == '\n') {
            break;  // unfinished string: Lua reports it; we just stop here
          }
          ++i_;
        }
        if (i_ < s_.size() && s_[i_] == c) ++i_;
      } else if (c == '[' && long_bracket_level() >= 0) {
        t.kind = Token::Kind::String;
        skip_long_bracket();
      } else {
        t.kind = Token::Kind::Punct;
        static const char* const multi[] = {"...", "==", "~=", "<=", ">=", "//", "::",
                                            "<<", ">>", ".."};
        t.text = std::string(1, c);
        for (const char* m : multi) {
          const std::string mm = m;
          if (s_.compare(i_, mm.size(), mm) == 0) {
            t.text = mm;
            break;
          }
        }
        i_ += t.text.size();
      }
      out.push_back(std::move(t));
    }
    return out;
  }

 private:
  char peek(std::size_t k) const { return i_ + k < s_.size() ? s_[i_ + k] : '\0'; }
  void newline() {
    ++i_;
    ++line_;
    line_start_ = i_;
  }
  // At '[': the level of a long bracket `[==[` starting here, or -1.
  int long_bracket_level() const {
    std::size_t j = i_ + 1;
    int level = 0;
    while (j < s_.size() && s_[j] == '=') {
      ++j;
      ++level;
    }
    return j < s_.size() && s_[j] == '[' ? level : -1;
  }
  void skip_long_bracket() {
    const int level = long_bracket_level();
    i_ += static_cast<std::size_t>(level) + 2;
    const std::string close = "]" + std::string(static_cast<std::size_t>(level), '=') + "]";
    while (i_ < s_.size()) {
      if (s_[i_] == '\n') {
        newline();
        continue;
      }
      if (s_.compare(i_, close.size(), close) == 0) {
        i_ += close.size();
        return;
      }
      ++i_;
    }
  }

  const std::string& s_;
  std::size_t i_ = 0;
  int line_ = 1;
  std::size_t line_start_ = 0;
};

bool opens(const Token& t) {
  if (t.kind == Token::Kind::Punct) return t.text == "(" || t.text == "{" || t.text == "[";
  return t.kind == Token::Kind::Name &&
         (t.text == "function" || t.text == "if" || t.text == "do" || t.text == "repeat");
}
bool closes(const Token& t) {
  if (t.kind == Token::Kind::Punct) return t.text == ")" || t.text == "}" || t.text == "]";
  return t.kind == Token::Kind::Name && (t.text == "end" || t.text == "until");
}
bool is_punct(const Token& t, const char* p) { return t.kind == Token::Kind::Punct && t.text == p; }

}  // namespace

const Item* Group::keyed(const std::string& key) const {
  for (const Item& it : items) {
    if (!it.positional && it.key == key) return &it;
  }
  return nullptr;
}

const Item* Group::positional(std::size_t index0) const {
  std::size_t k = 0;
  for (const Item& it : items) {
    if (!it.positional) continue;
    if (k++ == index0) return &it;
  }
  return nullptr;
}

SourceMap::SourceMap(const std::string& text) : toks_(Lexer(text).run()) {}

int SourceMap::find_call(const std::string& name, int line, int occurrence, int* col) {
  int seen = 0;
  for (std::size_t i = 0; i < toks_.size(); ++i) {
    const Token& t = toks_[i];
    if (t.line > line) break;
    if (t.line != line || t.kind != Token::Kind::Name || t.text != name) continue;
    std::size_t open = i + 1;
    if (open < toks_.size() && is_punct(toks_[open], "(")) ++open;
    if (open >= toks_.size() || !is_punct(toks_[open], "{")) continue;
    if (seen++ != occurrence) continue;
    if (col) *col = t.col;
    std::size_t end = 0;
    return parse_group(open, &end);
  }
  return -1;
}

int SourceMap::find_return_table(int* line, int* col) {
  for (std::size_t i = toks_.size(); i-- > 1;) {
    if (!is_punct(toks_[i], "{")) continue;
    const Token& r = toks_[i - 1];
    if (r.kind != Token::Kind::Name || r.text != "return") continue;
    *line = toks_[i].line;
    *col = toks_[i].col;
    std::size_t end = 0;
    return parse_group(i, &end);
  }
  return -1;
}

std::size_t SourceMap::skip_expr(std::size_t i) const {
  int depth = 0;
  for (; i < toks_.size(); ++i) {
    const Token& t = toks_[i];
    if (depth == 0 && (is_punct(t, ",") || is_punct(t, ";") || is_punct(t, "}"))) break;
    if (opens(t)) ++depth;
    if (closes(t)) {
      if (depth == 0) break;
      --depth;
    }
  }
  return i;
}

int SourceMap::parse_group(std::size_t open, std::size_t* end) {
  if (auto it = group_at_.find(open); it != group_at_.end()) {
    *end = it->second.second;
    return it->second.first;
  }
  const int id = static_cast<int>(groups_.size());
  groups_.emplace_back();
  group_at_[open] = {id, toks_.size()};
  Group g;
  std::size_t i = open + 1;
  while (i < toks_.size() && !is_punct(toks_[i], "}")) {
    Item item;
    const Token& t = toks_[i];
    if (t.kind == Token::Kind::Name && i + 1 < toks_.size() && is_punct(toks_[i + 1], "=")) {
      item.positional = false;
      item.key = t.text;
      item.key_line = t.line;
      item.key_col = t.col;
      i += 2;
    } else if (is_punct(t, "[")) {
      // `[expr] = value`: not a name we can match; skip the key.
      item.positional = false;
      item.key_line = t.line;
      item.key_col = t.col;
      int depth = 0;
      for (; i < toks_.size(); ++i) {
        if (is_punct(toks_[i], "[")) ++depth;
        if (is_punct(toks_[i], "]") && --depth == 0) break;
      }
      i += 1;
      if (i < toks_.size() && is_punct(toks_[i], "=")) ++i;
    }
    if (i >= toks_.size()) break;
    item.value_line = toks_[i].line;
    item.value_col = toks_[i].col;
    if (is_punct(toks_[i], "{")) {
      std::size_t e = i;
      item.group = parse_group(i, &e);
      i = e + 1;  // past the closing brace
    }
    i = skip_expr(i);
    g.items.push_back(std::move(item));
    if (i < toks_.size() && (is_punct(toks_[i], ",") || is_punct(toks_[i], ";"))) ++i;
    else if (i < toks_.size() && !is_punct(toks_[i], "}")) ++i;  // malformed: make progress
  }
  *end = i;
  group_at_[open].second = i;
  groups_[static_cast<std::size_t>(id)] = std::move(g);
  return id;
}

}  // namespace itasc::dsl::detail
