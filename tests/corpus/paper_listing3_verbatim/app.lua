include "tasks.lua"
return Application{name = "x", itasc = my_composite_task}
