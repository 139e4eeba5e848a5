-- iTaSC level statechart (rFSM). Coordinates the composite task in the lifecycle of paper
-- fig. 3 (fsm/lifecycle.lua): commanded by the application, it commands the tasks
-- (e_configTasks, e_startTasks, e_stopTasks). Both tasks run together during the single
-- opening motion, so `running` has one sub-state here; another coordination (e.g. switching
-- keep_joint_config off once the handle is grasped) goes into this sub-chart.
local lifecycle = rfsm.library("lifecycle.lua")
return lifecycle.itasc{
  running = rfsm.state{
    opening = rfsm.state{},
    rfsm.transition{ src = 'initial', tgt = 'opening' },
  },
}
