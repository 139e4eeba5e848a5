-- The application level: the shipped lifecycle; the iTaSC level ends it with e_stop.
return rfsm.library("lifecycle.lua").application()
