local list = {}
for i = 1, 3 do list[i] = Task{name = "t" .. i} end
return Application{tasks = list}
