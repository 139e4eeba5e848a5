-- Task level statechart (rFSM) of keep_joint_config (CC_PDFJoints): the lifecycle of paper
-- fig. 3 (fsm/lifecycle.lua), commanded by the iTaSC level.
return rfsm.library("lifecycle.lua").task{}
