-- Task level statechart of pull_drawer_handle (rFSM): the lifecycle of the shipped library. The
-- iTaSC level decides when the task runs; this level only follows the lifecycle.
return rfsm.library("lifecycle.lua").task()
