-- The application level: the shipped lifecycle (e_stop from the iTaSC level ends it).
return rfsm.library("lifecycle.lua").application()
