-- The iTaSC level: the shipped lifecycle, running the move; a stall (e_stalled, raised by the
-- engine) ends the application.
return rfsm.library("lifecycle.lua").itasc{
  running = rfsm.state{
    moving = rfsm.state{entry = function() itasc.start_generator("home") end},
    blocked = rfsm.state{entry = function() itasc.raise("e_stop", "application") end},
    rfsm.transition{src = 'initial', tgt = 'moving'},
    rfsm.transition{src = 'moving', tgt = 'blocked', events = {'e_stalled'}},
  }}
