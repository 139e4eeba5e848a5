-- Task level statechart of keep_joint_config (rFSM): the lifecycle of the shipped library; the
-- preferred configuration is held from the moment the task runs.
return rfsm.library("lifecycle.lua").task{
  entry = {
    running = function() itasc.start_generator("desired_joint_config_generator") end,
  },
}
