-- A hostile model: it must end in one diagnostic, quickly.
include "../valid_one_file/app.lua"
return Application{name = "x"}
