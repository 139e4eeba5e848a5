return include "missing.lua"
