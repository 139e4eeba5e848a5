-- A long run (tests/runtime/test_long_run.cpp): a Panda that moves between two joint
-- configurations, switched by an event every second (e_tick, raised by the test's loop as a
-- host's events topic would), for an hour of simulated time. Each switch runs the statechart,
-- whose actions call itasc.* functions (a new goal, a weight).
return Application {
  dsl_version = '0.1',
  name = 'panda_hour',
  drivers = { Driver{name = "panda_driver", file = "file://panda_driver.lua", robot = "panda"}},
  setpoint_generators = {
    SetpointGenerator{
      name = "home",
      type = "trajectory_generators::SimpleGenerator6D",
      config = {{setpoint = {0.5, -0.3, 0.2, -1.8, 0.1, 1.9, 0.3}}},
      task = "go_home"}},
  itasc = iTASC {
    dsl_version = '0.1',
    name = 'panda_hour_itasc',
    fsm = FSM{fsm = "file://itasc_fsm.lua"},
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
      Task{name = "go_home", cc = CC{type = "iTaSC::CC_PDFJoints", config = {{Kp = 4.0}}}}}}}
