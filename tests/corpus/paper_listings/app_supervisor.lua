-- Application level statechart (rFSM). Coordinates the whole application in the lifecycle of
-- paper fig. 3, from the shipped library (fsm/lifecycle.lua): configuring -> configured ->
-- starting -> started -> running -> stopping -> stopped, and emergency on e_emergency.
-- It commands the iTaSC level (e_configITASC, e_startITASC, e_stopITASC) and waits for its
-- answers (e_ITASCConfigured, e_ITASCStarted, e_ITASCStopped); e_stop ends the run.
local lifecycle = rfsm.library("lifecycle.lua")
return lifecycle.application{}
