-- A hostile model: it must end in one diagnostic, quickly.
local t = {}
for i = 1, math.huge do
  t[i] = string.rep("x", 4096) .. i
end
return Application{name = "x"}
