-- A hostile model: it must end in one diagnostic, quickly.
local function depth(n)
  return 1 + depth(n + 1)
end
local d = depth(1)
return Application{name = "x"}
