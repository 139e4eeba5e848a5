-- A hostile model: it must end in one diagnostic, quickly.
while true do end
return Application{name = "x"}
