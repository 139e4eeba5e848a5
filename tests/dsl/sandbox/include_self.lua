return include "include_self.lua"
