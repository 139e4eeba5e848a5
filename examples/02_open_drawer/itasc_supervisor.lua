-- iTaSC level statechart (rFSM): the lifecycle of the shipped library, with the drawer opening
-- as its running state. Tasks are switched on and off and setpoint generators started here;
-- the engine raises e_<task>_converged, e_<generator>_finished, e_grasped and e_released.
local lifecycle = rfsm.library("lifecycle.lua")

local fsm = lifecycle.itasc{
  entry = {
    -- Only the reaching task holds the gripper until running; the pull waits for the grasp.
    configured = function() itasc.disable_task("open_drawer") end,
  },
  running = rfsm.state{
    -- (i) reach the handle: the gripper moves along the approach trajectory to the grasp pose.
    reaching = rfsm.state{
      entry = function()
        itasc.enable_task("pull_drawer_handle")
        itasc.start_generator("approach_trajectory_generator")
      end},
    -- (ii) grasp: close the gripper on the handle (the simulation attaches the drawer).
    grasping = rfsm.state{
      entry = function() itasc.raise("e_grasp") end},
    -- (iii) pull: hand over from the handle-relative task to the cupboard-relative one.
    opening = rfsm.state{
      entry = function()
        itasc.disable_task("pull_drawer_handle")
        itasc.enable_task("open_drawer")
        itasc.start_generator("open_drawer_trajectory_generator")
      end},
    releasing = rfsm.state{
      entry = function() itasc.raise("e_release") end},
    -- Done: tell the application level to stop.
    opened = rfsm.state{
      entry = function() itasc.raise("e_stop", "application") end},

    rfsm.transition{src = 'initial', tgt = 'reaching'},
    rfsm.transition{src = 'reaching', tgt = 'grasping', events = {'e_pull_drawer_handle_converged'}},
    rfsm.transition{src = 'grasping', tgt = 'opening', events = {'e_grasped'}},
    rfsm.transition{src = 'grasping', tgt = 'reaching', events = {'e_grasp_failed'}},
    rfsm.transition{src = 'opening', tgt = 'releasing', events = {'e_open_drawer_converged'}},
    rfsm.transition{src = 'releasing', tgt = 'opened', events = {'e_released'}},
  },
}

-- Raised by the engine (itasc run), not by a statechart.
for _, e in ipairs{'e_pull_drawer_handle_converged', 'e_grasped', 'e_grasp_failed',
                   'e_open_drawer_converged', 'e_released'} do
  fsm.external_events[#fsm.external_events + 1] = e
end
return fsm
