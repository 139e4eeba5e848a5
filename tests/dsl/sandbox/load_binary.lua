local f = assert(load("\27LuaT\0"))
