-- A hostile model: it must end in one diagnostic, quickly.
local chunk = assert(load("\27LuaT\0\25\147\r\n\26\n"))
return Application{name = "x"}
