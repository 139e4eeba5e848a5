-- Application level statechart (rFSM, paper fig. 3): the lifecycle of the shipped library. It
-- configures and starts the iTaSC level, runs until the iTaSC level reports the drawer open
-- (e_stop), then stops it; `stopped` is the application's final state.
return rfsm.library("lifecycle.lua").application()
