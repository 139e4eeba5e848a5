-- The only robot has no moving joint: the solver layout threw (exit 134).
return Application {
  name = 'stiff_app',
  drivers = { Driver{name = "driver", type = "itasc::SimulationDriver", robot = "stiff"}},
  itasc = iTASC {
    name = 'stiff_task',
    robots = { Robot{name = "stiff", type = "itasc::panda", config = {{urdf = "file://stiff.urdf"}}} },
    scene = {
      SceneElement{robot = "stiff",
        location = Frame{
          M = Rotation{X_x=1, Y_x=0, Z_x=0, X_y=0, Y_y=1, Z_y=0, X_z=0, Y_z=0, Z_z=1},
          p = Vector{X=0.0, Y=0.0, Z=0.0}}}},
    task_settings = {},
    solver = Solver{name = "Solver", type = "iTaSC::WDLSPriorVelSolver"},
    tasks = {}}}
