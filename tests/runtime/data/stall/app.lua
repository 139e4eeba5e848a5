-- A stall (tests/runtime/test_faults.cpp): a Panda asked for a joint configuration whose fourth
-- joint lies beyond that joint's upper limit. The other joints arrive; panda_joint4 stops at its
-- limit with the task still asking for more, so the task's error stops decreasing. The engine
-- raises e_stalled; the iTaSC level's statechart gives up and stops the application.
return Application {
  dsl_version = '0.1',
  name = 'panda_stall',
  fsm = FSM{fsm = "file://app_fsm.lua"},
  drivers = { Driver{name = "panda_driver", file = "file://panda_driver.lua", robot = "panda"}},
  setpoint_generators = {
    SetpointGenerator{
      name = "home",
      type = "trajectory_generators::SimpleGenerator6D",
      -- panda_joint4's range is [-3.0718, -0.0698] rad: 0.4 cannot be reached.
      config = {{setpoint = {0.5, -0.3, 0.2, 0.4, 0.1, 1.9, 0.3}}},
      task = "go_home"}},
  itasc = iTASC {
    dsl_version = '0.1',
    name = 'panda_stall_itasc',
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
      Task{name = "go_home", cc = CC{type = "iTaSC::CC_PDFJoints", config = {{Kp = 2.0}}}}}}}
