-- A Panda arm holding its hand above a fixed point, written with four mistakes for `itasc check`
-- to find (README.md shows what it says and how to fix each).
return Application {
  dsl_version = '0.1',
  name = 'hold_above_point',
  drivers = { Driver{name = "panda_driver", type = "itasc::SimulationDriver", robot = "panda"}},
  setpoint_generators = {
    SetpointGenerator{
      name = "hold",
      type = "trajectory_generators::SimpleGenerator6D",
      -- Mistake 4: the property is called setpoint.
      config = {{num_outputs = 6, desired_values = {0, 0, 0.3, 0, 0, 0}}},
      task = "hold_above"}},
  itasc = iTASC {
    dsl_version = '0.1',
    name = 'hold_task',
    robots = { Robot{name = "panda", type = "itasc::panda"} },
    objects = { Object{name = "point", type = "iTaSC::FixedObject"} },
    scene = {
      SceneElement{robot = "panda",
        location = Frame{
          M = Rotation{X_x=1, Y_x=0, Z_x=0, X_y=0, Y_y=1, Z_y=0, X_z=0, Y_z=0, Z_z=1},
          p = Vector{X=0.0, Y=0.0, Z=0.0}}},
      SceneElement{object = "point",
        location = Frame{
          M = Rotation{X_x=1, Y_x=0, Z_x=0, X_y=0, Y_y=1, Z_y=0, X_z=0, Y_z=0, Z_z=1},
          p = Vector{X=0.5, Y=0.0, Z=0.2}}}},
    task_settings = {
      -- Mistake 1: a misspelled field.
      TaskSetting{task = "hold_above", weight = 1.0, priorty = 1,
                  o1 = "point.handle", o2 = "panda.panda_hand_tcp"}},
    solver = Solver{name = "Solver", type = "iTaSC::WDLSPriorVelSolver"},
    tasks = {
      Task{
        name = "hold_above",
        -- Mistake 2: two RotZ in a row, a chain that is singular everywhere.
        vkc = VKC{type = "iTaSC::VKC_sixDof",
                  config = {{chain = {"TransX", "TransY", "TransZ", "RotZ", "RotZ", "RotX"}}}},
        -- Mistake 3: the controller's type misspelled.
        cc = CC{type = "iTaSC::CC_sixDof_pf"}}}}}
