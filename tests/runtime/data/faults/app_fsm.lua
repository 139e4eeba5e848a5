-- The application level: the shipped lifecycle; e_emergency (a fault) ends it in emergency.
return rfsm.library("lifecycle.lua").application()
