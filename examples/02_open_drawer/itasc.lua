-- The composite task (listing 2 of the paper): the PR2 and the cupboard in the scene, the tasks
-- with their priorities and frames, and the solver.
include "tasks.lua"

-- The arm that opens the drawer: its tool frame is o2 of both Cartesian tasks. Changing this one
-- word to l_gripper_tool_frame opens the drawer with the left arm (paper section VI; the tests
-- run that variant, tests/runtime/test_open_drawer.cpp).
local gripper = "pr2.r_gripper_tool_frame"

my_composite_task = iTASC {
  dsl_version = '0.1',
  name = 'open_drawer_task',
  uri = 'be.kuleuven.mech.rob.itasc.drawer_pr2',
  fsm = FSM{fsm = "file://itasc_supervisor.lua"},
  robots = { Robot{
    name = "pr2",
    package = "itasc_pr2",
    type = "iTaSC::pr2Robot",
    config = {"file://pr2robot.cpf"}}},
  objects = { Object{
    name = "upper_drawer",
    package = "itasc_cupboard",
    type = "itasc::Cupboard"}},
  scene = {
    -- The PR2's base frame is the world frame.
    SceneElement {
      robot = "pr2",
      location = Frame {
        M = Rotation{X_x=1, Y_x=0, Z_x=0, X_y=0, Y_y=1, Z_y=0, X_z=0, Y_z=0, Z_z=1},
        p = Vector{X=0.0, Y=0.0, Z=0.0}}},
    -- The paper puts the drawer at (2.8, 0, 0.5), out of reach of a PR2 standing at the origin
    -- (its tool frames reach at most 0.95 m in front of the base). Here the cupboard's front
    -- stands 0.85 m in front of the robot, centred between the shoulders so that either arm
    -- reaches it: the closed handle (0.04 m before the front, 0.75 m high) is 0.81 m away,
    -- bent-arm reach for the gripper, and pulled out 0.35 m it is 0.46 m away, where the elbow
    -- is still clear of its flex limit.
    SceneElement {
      object = "upper_drawer",
      location = Frame {
        M = Rotation{X_x=1, Y_x=0, Z_x=0, X_y=0, Y_y=1, Z_y=0, X_z=0, Y_z=0, Z_z=1},
        p = Vector{X=0.8, Y=0.0, Z=0.0}}}},
  task_settings = {
    -- Reach the handle and hold the grasp pose: cylindrical coordinates around the handle bar.
    TaskSetting{
      task = "pull_drawer_handle",
      weight = 1.0,
      priority = 1,
      o1 = "upper_drawer.handle",
      o2 = gripper},
    -- Pull: the gripper's pose in the cupboard's frame, moved along the drawer's axis.
    TaskSetting{
      task = "open_drawer",
      weight = 1.0,
      priority = 1,
      o1 = "upper_drawer.cupboard",
      o2 = gripper},
    TaskSetting{
      task = "avoid_joint_limits",
      weight = 1.0,
      priority = 2,
      robot = "pr2"},
    TaskSetting{
      task = "keep_joint_config",
      weight = 1.0,
      priority = 3,
      robot = "pr2"}},
  solver = Solver{
    name="Solver",
    package="wlds_prior_vel_solver",
    type="iTaSC::WDLSPriorVelSolver"},
  tasks = my_tasks}
