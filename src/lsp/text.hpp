// What the text around a position says, read with a small Lua scanner (strings, long strings,
// comments, braces): which constructor's table the cursor is in, which field it writes, whether
// it is inside a string. It works on half-typed text, where the model cannot be loaded at all.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace itasc::lsp {

struct Position {
  int line = 0;       // 0-based
  int character = 0;  // 0-based, in bytes of the line (the shipped models are ASCII)
};
struct Range {
  Position start, end;
};

std::size_t offset_of(std::string_view text, Position p);
Position position_of(std::string_view text, std::size_t offset);

// A table being written: `Task{` (ctor "Task"), `config = {` (key "config"), `{` (neither).
struct OpenTable {
  std::string ctor;
  std::string key;         // the field this table is the value of, "" for array entries
  std::size_t offset = 0;  // of the '{'
};

struct Context {
  std::vector<OpenTable> tables;  // outermost first
  bool in_string = false;
  bool in_comment = false;
  std::size_t string_start = 0;  // offset just after the opening quote
  std::string string_prefix;     // the string's text up to the cursor
  std::string key;               // the field whose value is being written (`type = "...`)
  std::string word;              // the identifier being typed, up to the cursor

  // The innermost constructor the cursor is in ("" when none).
  std::string ctor() const;
};

Context context_at(std::string_view text, std::size_t offset);

// `name = "x"` written directly in a constructor's table, with where "x" is.
struct NamedEntity {
  std::string ctor;  // Task, Robot, Object, ...
  std::string name;
  std::size_t offset = 0;  // of the name's first character
  std::size_t end = 0;     // of the entity's table's closing brace (or the text's end)
  std::size_t begin = 0;   // of the constructor's name
};
std::vector<NamedEntity> named_entities(std::string_view text);

// The token at `offset`: a quoted string (without quotes; `quoted` set) or an identifier.
struct Token {
  std::string text;
  std::size_t begin = 0, end = 0;  // offsets, quotes excluded
  bool quoted = false;
};
Token token_at(std::string_view text, std::size_t offset);

// The range to underline for a diagnostic at 1-based line and column (column 0: unknown): the
// whole token there, or the line's text when the column is unknown.
Range token_range(std::string_view text, int line, int column);

}  // namespace itasc::lsp
