-- The drawer-opening application of the iTaSC DSL paper (section II, listing 1), complete: the
-- PR2 (i) reaches for the handle of the upper drawer, (ii) grasps it, (iii) pulls the drawer
-- open, (iv) keeps close to a preferred joint configuration at a lower priority and (v) stays
-- away from its joint limits, sequenced by the statecharts of the three levels.
-- The composite task comes from itasc.lua (listing 2), which takes its tasks from tasks.lua
-- (listing 3); both define globals, as in the paper.
include "itasc.lua"

return Application {
  dsl_version = '0.1',
  name = 'drawer_opening',
  uri = 'be.kuleuven.mech.rob.app.drawer_pr2',
  fsm = FSM{fsm = "file://app_supervisor.lua"},
  setpoint_generators = {
    -- (i) reach: the feature coordinates of pull_drawer_handle from where the gripper is to the
    -- grasp pose (all zero: the tool frame on the handle frame).
    SetpointGenerator{
      name="approach_trajectory_generator",
      type="trajectory_generators::nAxesGeneratorPos",
      package="naxes_joint_generator",
      config={"file://approach_traj_gen.cpf"},
      task="pull_drawer_handle"},
    -- (iii) pull: the gripper 0.35 m out along the drawer's axis, from where it grasped.
    SetpointGenerator{
      name="open_drawer_trajectory_generator",
      type="trajectory_generators::nAxesGeneratorPos",
      package="naxes_joint_generator",
      config={"file://open_drawer_traj_gen.cpf"},
      task="open_drawer"},
    -- (iv) the preferred joint configuration.
    SetpointGenerator{
      name="desired_joint_config_generator",
      type="trajectory_generators::SimpleGenerator6D",
      package="simple_generator_6d",
      config={"file://desired_jnt_config.cpf"},
      task="keep_joint_config"}},
  drivers = { Driver{
    name="pr2_driver",
    file="file://pr2driver.lua",
    robot="pr2"}},
  itasc = my_composite_task}
