-- A hostile model: it must end in one diagnostic, quickly.
local t = {1, 2}
for i = 1, 20 do t = {t, t} end
local app = Application{name = "x", itasc = t}
if true then return app end
return Application{name = "x"}
