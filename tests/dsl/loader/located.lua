-- Fixture for the loader's source locations (test_loader.cpp): do not reflow.
include "sub/part.lua"
local shared = Vector{X = 1, Y = 2, Z = 3}
return Application {
  name = "located",   -- a comment with { braces } and name = decoys
  note = [[ a long string
with name = "decoy" and } braces ]],
  list = {
    "first",
    { inner = 4.0,
      deep = {true, false} },
    Vector{X = 0, Y = 0, Z = 0}, Vector{X = 9, Y = 9, Z = 9},
  },
  alias = iTaSC{name = "i"},
  shared = shared,
  from_include = part_value,
  fn = function(a, b) return a, b end, after_fn = 1,
  [42] = "numeric key",
}
