-- 2000 joint-space tasks at 2000 priorities: the solver problem used to allocate tens of GB
-- (every task has its rows in every level). Now a diagnostic says the limit.
local settings, tasks = {}, {}
for i = 1, 2000 do
  settings[i] = TaskSetting{task = "keep_" .. i, weight = 1.0, priority = i, robot = "pr2"}
  tasks[i] = Task{name = "keep_" .. i, cc = CC{type = "iTaSC::CC_PDFJoints"}}
end
return Application {
  name = 'many_tasks',
  drivers = { Driver{name = "pr2_driver", type = "itasc::SimulationDriver", robot = "pr2"}},
  itasc = iTASC {
    name = 'many_tasks_task',
    robots = { Robot{name = "pr2", type = "iTaSC::pr2Robot"} },
    scene = {
      SceneElement{robot = "pr2",
        location = Frame{
          M = Rotation{X_x=1, Y_x=0, Z_x=0, X_y=0, Y_y=1, Z_y=0, X_z=0, Y_z=0, Z_z=1},
          p = Vector{X=0.0, Y=0.0, Z=0.0}}}},
    task_settings = settings,
    solver = Solver{name = "Solver", type = "iTaSC::WDLSPriorVelSolver"},
    tasks = tasks}}
