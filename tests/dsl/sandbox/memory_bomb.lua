local t = {}
local s = string.rep("x", 10000)
while true do
  t[#t + 1] = s .. #t
end
