-- iTaSC level statechart (rFSM): reach the start pose, then trace on e_start_tracing until the
-- generator has drawn its periods or e_stop_tracing comes, then stop the application. Standing in
-- for an operator, `ready` raises e_start_tracing itself; with a ROS driver it may come from
-- outside instead (delete the raise). Tracing switches the controller from the full pose to the
-- spot alone.
local fsm = rfsm.library("lifecycle.lua").itasc{
  entry = {configured = function() itasc.disable_task("cartesian_tracing") end},
  running = rfsm.state{
    approaching = rfsm.state{entry = function() itasc.start_generator("start_pose_generator") end},
    ready = rfsm.state{entry = function() itasc.raise("e_start_tracing") end},
    tracing = rfsm.state{entry = function() itasc.disable_task("reach_start"); itasc.enable_task("cartesian_tracing")
                                            itasc.start_generator("lissajous_generator") end},
    traced = rfsm.state{entry = function() itasc.raise("e_stop", "application") end},
    rfsm.transition{src = 'initial', tgt = 'approaching'},
    rfsm.transition{src = 'approaching', tgt = 'ready', events = {'e_reach_start_converged'}},
    rfsm.transition{src = 'ready', tgt = 'tracing', events = {'e_start_tracing'}},
    rfsm.transition{src = 'tracing', tgt = 'traced', events = {'e_stop_tracing', 'e_lissajous_generator_finished'}}}}
-- Raised by the engine or from outside, not by a statechart.
for _, e in ipairs{'e_reach_start_converged', 'e_start_tracing', 'e_stop_tracing', 'e_lissajous_generator_finished'} do
  table.insert(fsm.external_events, e) end
return fsm
