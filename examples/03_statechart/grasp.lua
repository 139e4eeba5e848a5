-- A grasp supervisor on its own: approach the handle, close the gripper, and either hold or try
-- again. `itasc fsm grasp.lua --events ...` runs it on a list of events and prints each step.
--
--   idle --e_go--> approaching --e_reached--> closing --e_grasped--> holding
--                        ^                       |
--                        +-----e_grasp_failed----+   (at most three tries, then failed)
local tries = 0

return rfsm.state{
  -- Events a statechart does not raise itself come from outside (the engine, a driver, you).
  external_events = {'e_go', 'e_reached', 'e_grasped', 'e_grasp_failed'},

  idle = rfsm.state{},
  approaching = rfsm.state{
    entry = function()
      tries = tries + 1
      itasc.enable_task("reach_handle")
      itasc.start_generator("approach")
    end,
    exit = function() itasc.disable_task("reach_handle") end},
  closing = rfsm.state{
    entry = function() itasc.raise("e_grasp") end},
  holding = rfsm.state{
    entry = function() itasc.enable_task("hold_handle") end},
  failed = rfsm.state{},

  rfsm.transition{src = 'initial', tgt = 'idle'},
  rfsm.transition{src = 'idle', tgt = 'approaching', events = {'e_go'}},
  rfsm.transition{src = 'approaching', tgt = 'closing', events = {'e_reached'}},
  rfsm.transition{src = 'closing', tgt = 'holding', events = {'e_grasped'}},
  -- Guards run first; of two transitions on the same event, the one whose guard holds is taken.
  rfsm.transition{src = 'closing', tgt = 'approaching', events = {'e_grasp_failed'},
                  guard = function() return tries < 3 end},
  rfsm.transition{src = 'closing', tgt = 'failed', events = {'e_grasp_failed'},
                  guard = function() return tries >= 3 end},
}
