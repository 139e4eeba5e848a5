-- The level lifecycle of the iTaSC DSL paper (fig. 3), shared by the Application, iTaSC and
-- Task levels:
--
--   configuring -> configured -> starting -> started -> running -> stopping -> stopped
--   and, from any of them, emergency on e_emergency.
--
-- `running` is where a level's own behaviour goes: pass a (composite) state as `running`.
-- Levels talk by events; commands go down, acknowledgements go up:
--
--   application                 itasc                          tasks
--   configuring  --e_configITASC-->  configuring -> configured --e_configTasks--> configured
--   configured  <--e_ITASCConfigured--           <--e_TaskConfigured--
--   starting     --e_startITASC-->   starting -> started     --e_startTasks-->  started
--   started     <--e_ITASCStarted--              <--e_TaskStarted--
--   running  (e_stop from the host or from its own sub-chart)
--   stopping     --e_stopITASC-->    stopping -> stopped     --e_stopTasks-->   stopped
--   stopped     <--e_ITASCStopped--              <--e_TaskStopped--
--   emergency    --e_emergency-->    emergency               --e_emergency-->   emergency
--
-- Use: local lifecycle = rfsm.library("lifecycle.lua")
--      return lifecycle.itasc{ running = rfsm.state{ ... } }
-- Options: running (a state), entry / exit (tables of functions by state name, run after the
-- lifecycle's own action), transitions (extra transitions at the root, e.g. out of running).

local M = {}

local order = { 'configuring', 'configured', 'starting', 'started', 'running', 'stopping', 'stopped' }

-- The lifecycle's own action of a state, then the model's.
local function both(own, mine)
  if own and mine then return function(...) own(...); mine(...) end end
  return own or mine
end

local function build(level, opts)
  opts = opts or {}
  local entry = opts.entry or {}
  local exit = opts.exit or {}
  local root = { external_events = level.external_events }
  for _, name in ipairs(order) do
    if name == 'running' then
      root.running = opts.running or rfsm.state{}
      root.running.entry = both(root.running.entry, entry.running)
      root.running.exit = both(root.running.exit, exit.running)
    else
      root[name] = rfsm.state{ entry = both(level.entry[name], entry[name]), exit = exit[name] }
    end
  end
  root.emergency = rfsm.state{ entry = both(level.entry.emergency, entry.emergency), exit = exit.emergency }
  root[#root + 1] = rfsm.transition{ src = 'initial', tgt = 'configuring' }
  for _, t in ipairs(level.transitions) do
    root[#root + 1] = rfsm.transition{ src = t[1], tgt = t[2], events = { t[3] } }
  end
  for _, name in ipairs(order) do
    root[#root + 1] = rfsm.transition{ src = name, tgt = 'emergency', events = { 'e_emergency' }, pn = 10 }
  end
  for _, t in ipairs(opts.transitions or {}) do root[#root + 1] = t end
  return rfsm.state(root)
end

-- The Application level: drives the iTaSC level.
function M.application(opts)
  return build({
    external_events = { 'e_stop', 'e_emergency' },
    entry = {
      configuring = function() itasc.raise('e_configITASC', 'itasc') end,
      starting = function() itasc.raise('e_startITASC', 'itasc') end,
      stopping = function() itasc.raise('e_stopITASC', 'itasc') end,
      emergency = function() itasc.raise('e_emergency', 'itasc') end,
    },
    transitions = {
      { 'configuring', 'configured', 'e_ITASCConfigured' },
      { 'configured', 'starting', 'e_done' },
      { 'starting', 'started', 'e_ITASCStarted' },
      { 'started', 'running', 'e_done' },
      { 'running', 'stopping', 'e_stop' },
      { 'stopping', 'stopped', 'e_ITASCStopped' },
    },
  }, opts)
end

-- The iTaSC (composite task) level: commanded by the application, commands the tasks.
function M.itasc(opts)
  return build({
    external_events = { 'e_configITASC', 'e_startITASC', 'e_stopITASC', 'e_emergency' },
    entry = {
      configured = function()
        itasc.raise('e_configTasks', 'tasks')
        itasc.raise('e_ITASCConfigured', 'application')
      end,
      starting = function() itasc.raise('e_startTasks', 'tasks') end,
      started = function() itasc.raise('e_ITASCStarted', 'application') end,
      stopping = function() itasc.raise('e_stopTasks', 'tasks') end,
      stopped = function() itasc.raise('e_ITASCStopped', 'application') end,
      emergency = function() itasc.raise('e_emergency', 'tasks') end,
    },
    transitions = {
      { 'configuring', 'configured', 'e_configITASC' },
      { 'configured', 'starting', 'e_startITASC' },
      { 'starting', 'started', 'e_done' },
      { 'started', 'running', 'e_done' },
      { 'running', 'stopping', 'e_stopITASC' },
      { 'stopping', 'stopped', 'e_done' },
    },
  }, opts)
end

-- The Task level: commanded by the iTaSC level.
function M.task(opts)
  return build({
    external_events = { 'e_configTasks', 'e_startTasks', 'e_stopTasks', 'e_emergency' },
    entry = {
      configured = function() itasc.raise('e_TaskConfigured', 'itasc') end,
      started = function() itasc.raise('e_TaskStarted', 'itasc') end,
      stopped = function() itasc.raise('e_TaskStopped', 'itasc') end,
    },
    transitions = {
      { 'configuring', 'configured', 'e_configTasks' },
      { 'configured', 'starting', 'e_startTasks' },
      { 'starting', 'started', 'e_done' },
      { 'started', 'running', 'e_done' },
      { 'running', 'stopping', 'e_stopTasks' },
      { 'stopping', 'stopped', 'e_done' },
    },
  }, opts)
end

return M
