-- The base model of the fault tests (tests/runtime/test_faults.cpp): a Panda moved towards a
-- joint configuration by one joint-space task, sequenced by the shipped lifecycle, with
-- components that go wrong on purpose (tests/runtime/fault_types.cpp; `itasc_faulty` knows
-- them). Each test edits one setting of this copy so that one source faults.
return Application {
  dsl_version = '0.1',
  name = 'panda_faults',
  fsm = FSM{fsm = "file://app_fsm.lua"},
  drivers = { Driver{name = "panda_driver", file = "file://panda_driver.lua", robot = "panda"}},
  setpoint_generators = {
    SetpointGenerator{
      name = "home",
      type = "test::FaultyGenerator",
      config = {{setpoint = {0.5, -0.3, 0.2, -1.8, 0.1, 1.9, 0.3}, fault_after = 1000.0,
                 fault_index = 3, fault_value = "nan", fault_in = "position"}},
      task = "go_home"}},
  itasc = iTASC {
    dsl_version = '0.1',
    name = 'panda_faults_itasc',
    fsm = FSM{fsm = "file://itasc_fsm.lua"},
    robots = { Robot{name = "panda", type = "itasc::panda"} },
    scene = {
      SceneElement{robot = "panda",
        location = Frame{
          M = Rotation{X_x=1, Y_x=0, Z_x=0, X_y=0, Y_y=1, Z_y=0, X_z=0, Y_z=0, Z_z=1},
          p = Vector{X=0.0, Y=0.0, Z=0.0}}}},
    task_settings = {
      TaskSetting{task = "go_home", weight = 1.0, priority = 1, robot = "panda"}},
    solver = Solver{name = "Solver", type = "test::FailingSolver",
                    config = {{fail_after = 0, fail_level = 1}}},
    tasks = {
      Task{
        name = "go_home",
        cc = CC{type = "test::FaultyController",
                config = {{Kp = 2.0, fault_after = 0, fault_index = 2, fault_value = "inf"}}}}}}}
