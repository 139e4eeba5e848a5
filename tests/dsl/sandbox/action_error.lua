local function check(x)
  error("bad value " .. x)
end
return function() check(3) end
