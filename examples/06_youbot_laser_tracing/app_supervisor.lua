-- Application level statechart (rFSM): the shipped lifecycle; the iTaSC level ends the run with
-- e_stop when the figure is drawn.
return rfsm.library("lifecycle.lua").application()
