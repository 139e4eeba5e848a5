-- A hostile model: it must end in one diagnostic, quickly.
local lfs = require "lfs"
return Application{name = "x"}
