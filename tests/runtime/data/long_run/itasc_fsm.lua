-- Two states, one per configuration; e_tick (every second, from the host) switches.
return rfsm.state{
  external_events = {'e_tick'},
  there = rfsm.state{entry = function()
    itasc.start_generator("home")
    itasc.set_goal("home", 0.5, -0.3, 0.2, -1.8, 0.1, 1.9, 0.3)
    itasc.set_weight("go_home", 1.0)
  end},
  back = rfsm.state{entry = function()
    itasc.set_goal("home", 0.1, 0.2, -0.2, -2.2, 0.3, 1.5, 0.6)
    itasc.set_weight("go_home", 0.8)
  end},
  rfsm.transition{src = 'initial', tgt = 'there'},
  rfsm.transition{src = 'there', tgt = 'back', events = {'e_tick'}},
  rfsm.transition{src = 'back', tgt = 'there', events = {'e_tick'}},
}
