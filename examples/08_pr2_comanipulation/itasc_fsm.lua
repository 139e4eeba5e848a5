-- The iTaSC level: approach and grasp the tray with both hands, carry it with the person until
-- the person lets go (the admittance task converges: no push for its idle_time) or an operator
-- raises e_put_down, put it down, release it.
local function tasks(on, off) for _, t in ipairs(on) do itasc.enable_task(t) end for _, t in ipairs(off) do itasc.disable_task(t) end end
local reached = {}  -- the hands on their handles (each task converges once per approach)
local function hand(task) return function() reached[task] = true; return reached.reach_left and reached.reach_right end end
local fsm = rfsm.library("lifecycle.lua").itasc{
  entry = {configured = function() tasks({}, {"hold_grasp", "follow_person", "place_tray"})
    itasc.start_generator("look_at_tray_gen"); itasc.start_generator("keep_posture_gen") end},
  running = rfsm.state{
    approaching = rfsm.state{entry = function() reached = {}; itasc.start_generator("reach_left_gen"); itasc.start_generator("reach_right_gen") end},
    grasping = rfsm.state{entry = function() itasc.raise("e_grasp") end},
    carrying = rfsm.state{entry = function() tasks({"hold_grasp", "follow_person"}, {"reach_left", "reach_right"}); itasc.start_generator("hold_grasp_gen") end},
    putting_down = rfsm.state{entry = function() tasks({"place_tray"}, {"follow_person"}); itasc.start_generator("place_tray_gen") end},
    releasing = rfsm.state{entry = function() itasc.raise("e_release") end},
    done = rfsm.state{entry = function() tasks({}, {"place_tray", "hold_grasp"}); itasc.raise("e_stop", "application") end},
    rfsm.transition{src = "initial", tgt = "approaching"},
    rfsm.transition{src = "approaching", tgt = "grasping", events = {"e_reach_left_converged"}, guard = hand("reach_left")},
    rfsm.transition{src = "approaching", tgt = "grasping", events = {"e_reach_right_converged"}, guard = hand("reach_right")},
    rfsm.transition{src = "grasping", tgt = "carrying", events = {"e_grasped"}},
    rfsm.transition{src = "grasping", tgt = "approaching", events = {"e_grasp_failed"}},
    rfsm.transition{src = "carrying", tgt = "putting_down", events = {"e_follow_person_converged", "e_put_down"}},
    rfsm.transition{src = "putting_down", tgt = "releasing", events = {"e_place_tray_converged"}},
    rfsm.transition{src = "releasing", tgt = "done", events = {"e_released"}}}}
-- Raised by the driver (e_grasped, e_grasp_failed, e_released) or an operator (e_put_down).
for _, e in ipairs{"e_grasped", "e_grasp_failed", "e_released", "e_put_down"} do table.insert(fsm.external_events, e) end
return fsm
