-- Task level statechart (rFSM) of pull_drawer_handle (CC_sixDof_pff): the lifecycle of paper
-- fig. 3 (fsm/lifecycle.lua), commanded by the iTaSC level.
return rfsm.library("lifecycle.lua").task{}
