-- A valid model in one file: the base of the robust_* cases (each derive.txt changes one thing).
return Application {
  dsl_version = '0.1',
  name = 'open_drawer',
  drivers = { Driver{
    name = "pr2_driver",
    type = "itasc::SimulationDriver",
    robot = "pr2"}},
  setpoint_generators = {
    SetpointGenerator{
      name = "trajectory",
      type = "trajectory_generators::nAxesGeneratorPos",
      config = {{max_vel = 0.1, max_acc = 0.2}},
      task = "pull_drawer_handle"}},
  itasc = iTASC {
    dsl_version = '0.1',
    name = 'open_drawer_task',
    robots = { Robot{name = "pr2", type = "iTaSC::pr2Robot"} },
    objects = { Object{name = "upper_drawer", type = "iTaSC::FixedObject"} },
    scene = {
      SceneElement{robot = "pr2",
        location = Frame{
          M = Rotation{X_x=1, Y_x=0, Z_x=0, X_y=0, Y_y=1, Z_y=0, X_z=0, Y_z=0, Z_z=1},
          p = Vector{X=0.0, Y=0.0, Z=0.0}}},
      SceneElement{object = "upper_drawer",
        location = Frame{
          M = Rotation{X_x=1, Y_x=0, Z_x=0, X_y=0, Y_y=1, Z_y=0, X_z=0, Y_z=0, Z_z=1},
          p = Vector{X=0.75, Y=-0.19, Z=0.75}}}},
    task_settings = {
      TaskSetting{task = "pull_drawer_handle", weight = 1.0, priority = 1,
                  o1 = "upper_drawer.handle", o2 = "pr2.r_gripper_tool_frame"},
      TaskSetting{task = "keep_joint_config", weight = 1.0, priority = 2, robot = "pr2"}},
    solver = Solver{name = "Solver", type = "iTaSC::WDLSPriorVelSolver"},
    tasks = {
      Task{
        name = "pull_drawer_handle",
        vkc = VKC{type = "iTaSC::VKC_sixDof",
                  config = {{chain = {"TransZ", "RotZ", "TransX", "RotX", "RotY", "RotZ"}}}},
        cc = CC{type = "iTaSC::CC_sixDof_pff"}},
      Task{
        name = "keep_joint_config",
        cc = CC{type = "iTaSC::CC_PDFJoints"}}}}}
