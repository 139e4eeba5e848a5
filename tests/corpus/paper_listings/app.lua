-- The paper's listings 1-3 as printed (typos corrected): the base of the paper_* corpus cases,
-- each one edit of it (derive.txt). The complete application that runs is examples/02_open_drawer.
-- The drawer-opening application of the iTaSC DSL paper (listing 1): a PR2 pulls open the upper
-- drawer of a cupboard while keeping close to a preferred joint configuration.
-- The composite task comes from itasc.lua (listing 2), which takes its tasks from tasks.lua
-- (listing 3); both define globals, as in the paper.
include "itasc.lua"

return Application {
  dsl_version = '0.1',
  name = 'simple_open_drawer',
  uri = 'be.kuleuven.mech.rob.app.drawer_simpr2',
  fsm = FSM{fsm = "file://app_supervisor.lua"},
  setpoint_generators = {
    SetpointGenerator{
      name="open_drawer_trajectory_generator",
      type="trajectory_generators::nAxesGeneratorPos",
      package="naxes_joint_generator",
      config={"file://open_drawer_traj_gen.cpf"},
      task="pull_drawer_handle"},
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
