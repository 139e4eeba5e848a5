-- The composite task (listing 2 of the paper): the PR2 and the drawer in the scene, the two
-- tasks with their priorities and frames, and the solver.
include "tasks.lua"

my_composite_task = iTASC {
  dsl_version = '0.1',
  name = 'simple_open_drawer_task',
  uri = 'be.kuleuven.mech.rob.itasc.drawer_pr2',
  fsm = FSM{fsm = "file://itasc_supervisor.lua"},
  robots = { Robot{
    name = "pr2",
    package = "itasc_pr2",
    type = "iTaSC::pr2Robot",
    config = {"file://pr2robot.cpf"}}},
  objects = { Object{
    name = "upper_drawer",
    package = "fixed_object",
    type = "iTaSC::FixedObject"}},
  scene = {
    -- The PR2's base frame is the world frame.
    SceneElement {
      robot = "pr2",
      location = Frame {
        M = Rotation{X_x=1, Y_x=0, Z_x=0, X_y=0, Y_y=1, Z_y=0, X_z=0, Y_z=0, Z_z=1},
        p = Vector{X=0.0, Y=0.0, Z=0.0}}},
    -- The paper puts the drawer 2.8 m in front of the PR2, out of reach of its arms (the right
    -- shoulder is 0.188 m right of the base axis at torso height, and shoulder to gripper tool
    -- frame is about 1.0 m stretched). Here it stands 0.75 m in front, in line with the right
    -- shoulder and at about its height, so the right gripper reaches the handle bent and has
    -- room to follow the drawer as it opens along -X.
    SceneElement {
      object = "upper_drawer",
      location = Frame {
        M = Rotation{X_x=1, Y_x=0, Z_x=0, X_y=0, Y_y=1, Z_y=0, X_z=0, Y_z=0, Z_z=1},
        p = Vector{X=0.75, Y=-0.19, Z=0.75}}}},
  task_settings = {
    TaskSetting{
      task = "pull_drawer_handle",
      weight = 1.0,
      priority = 1,
      o1 = "upper_drawer.handle",
      o2 = "pr2.r_gripper_tool_frame"},
    TaskSetting{
      task = "keep_joint_config",
      weight = 1.0,
      priority = 2,
      robot = "pr2"}},
  solver = Solver{
    name="Solver",
    package="wlds_prior_vel_solver",
    type="iTaSC::WDLSPriorVelSolver"},
  tasks = my_tasks}
