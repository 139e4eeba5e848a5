-- The iTaSC level: the shipped lifecycle, running the move home; `checking` is entered when the
-- generator reports the setpoint (the fault tests make its entry fail).
return rfsm.library("lifecycle.lua").itasc{
  running = rfsm.state{
    moving = rfsm.state{entry = function() itasc.start_generator("home") end},
    checking = rfsm.state{entry = function() local check = 0 end},
    rfsm.transition{src = 'initial', tgt = 'moving'},
    rfsm.transition{src = 'moving', tgt = 'checking', events = {'e_go_home_converged'}},
  }}
