-- iTaSC level statechart (rFSM). Coordinates the composite task. Both tasks run in parallel during the
-- single opening motion, so running has no sub-states here.
-- Lifecycle: configuring -> configured -> starting -> started -> running -> stopping -> stopped,
-- and emergency on e_emergency from any active state.
return rfsm.state {
  configuring = rfsm.state{},
  configured = rfsm.state{},
  starting = rfsm.state{},
  started = rfsm.state{},
  running = rfsm.state{},
  stopping = rfsm.state{},
  stopped = rfsm.state{},
  emergency = rfsm.state{},

  rfsm.transition{src = 'initial', tgt = 'configuring'},
  rfsm.transition{src = 'configuring', tgt = 'configured', events = {'e_done'}},
  rfsm.transition{src = 'configured', tgt = 'starting', events = {'e_start'}},
  rfsm.transition{src = 'starting', tgt = 'started', events = {'e_done'}},
  rfsm.transition{src = 'started', tgt = 'running', events = {'e_run'}},
  rfsm.transition{src = 'running', tgt = 'stopping', events = {'e_stop'}},
  rfsm.transition{src = 'stopping', tgt = 'stopped', events = {'e_done'}},
  rfsm.transition{src = 'configuring', tgt = 'emergency', events = {'e_emergency'}},
  rfsm.transition{src = 'configured', tgt = 'emergency', events = {'e_emergency'}},
  rfsm.transition{src = 'starting', tgt = 'emergency', events = {'e_emergency'}},
  rfsm.transition{src = 'started', tgt = 'emergency', events = {'e_emergency'}},
  rfsm.transition{src = 'running', tgt = 'emergency', events = {'e_emergency'}},
  rfsm.transition{src = 'stopping', tgt = 'emergency', events = {'e_emergency'}},
}
