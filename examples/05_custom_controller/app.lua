-- A Panda arm moved to a home configuration by one joint-space task whose constraint controller
-- is not built in: my::CappedSpring, registered by custom_controller.cpp. `itasc check app.lua`
-- rejects the type (the built-in registry does not know it); the program's own registry accepts
-- it and checks its properties (Kp, max_speed) like any built-in one's.
return Application {
  dsl_version = '0.1',
  name = 'panda_home',
  drivers = { Driver{name = "panda_driver", type = "itasc::SimulationDriver", robot = "panda"}},
  setpoint_generators = {
    SetpointGenerator{
      name = "home",
      type = "trajectory_generators::SimpleGenerator6D",
      config = {{setpoint = {0.5, -0.3, 0.2, -1.8, 0.1, 1.9, 0.3}}},
      task = "go_home"}},
  itasc = iTASC {
    dsl_version = '0.1',
    name = 'panda_home_task',
    robots = { Robot{name = "panda", type = "itasc::panda"} },
    scene = {
      SceneElement{robot = "panda",
        location = Frame{
          M = Rotation{X_x=1, Y_x=0, Z_x=0, X_y=0, Y_y=1, Z_y=0, X_z=0, Y_z=0, Z_z=1},
          p = Vector{X=0.0, Y=0.0, Z=0.0}}}},
    task_settings = {
      TaskSetting{task = "go_home", weight = 1.0, priority = 1, robot = "panda"}},
    solver = Solver{name = "Solver", type = "iTaSC::WDLSPriorVelSolver"},
    tasks = {
      Task{
        name = "go_home",
        cc = CC{type = "my::CappedSpring", config = {{Kp = 4.0, max_speed = 0.5}}}}}}}
