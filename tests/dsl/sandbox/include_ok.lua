local part = include "sub/part.lua"
return part.value + 1
