// A light reading of Lua source text, enough to find where each field of a table constructor is
// written: tokens, and the items of each `{...}` (its `key =` entries and positional entries).
// Lua itself only tells a constructor the line of its call; this recovers the rest.
#pragma once

#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace itasc::dsl::detail {

struct Token {
  enum class Kind { Name, String, Number, Punct };
  Kind kind = Kind::Punct;
  std::string text;
  int line = 0;
  int col = 0;
};

struct Item {
  std::string key;  // empty for a positional entry or a `[expr] =` entry
  bool positional = true;
  int key_line = 0, key_col = 0;
  int value_line = 0, value_col = 0;
  int group = -1;  // the value is a bare `{...}`: its group
};

struct Group {
  std::vector<Item> items;
  const Item* keyed(const std::string& key) const;
  const Item* positional(std::size_t index0) const;  // the index0-th positional entry
};

class SourceMap {
 public:
  explicit SourceMap(const std::string& text);

  // The group of the `occurrence`-th (0-based) call `name{` or `name({` written on `line`, and the
  // column of `name`; -1 when not found.
  int find_call(const std::string& name, int line, int occurrence, int* col);
  // The group of the last `return {` of the text (a file that returns a plain table, as driver
  // files do), with the position of its `{`; -1 when there is none.
  int find_return_table(int* line, int* col);
  const Group& group(int id) const { return groups_[static_cast<std::size_t>(id)]; }

 private:
  int parse_group(std::size_t open, std::size_t* end);
  std::size_t skip_expr(std::size_t i) const;

  std::vector<Token> toks_;
  std::vector<Group> groups_;
  std::unordered_map<std::size_t, std::pair<int, std::size_t>> group_at_;  // `{` -> (group, `}`)
};

}  // namespace itasc::dsl::detail
