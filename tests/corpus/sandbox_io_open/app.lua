-- A hostile model: it must end in one diagnostic, quickly.
local f = io.open("/etc/passwd")
return Application{name = "x"}
