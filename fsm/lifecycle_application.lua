-- The application level's lifecycle (paper fig. 3) with an empty `running` state; see lifecycle.lua
-- for the events and for plugging in a level's own running sub-chart.
return rfsm.library("lifecycle.lua").application()
