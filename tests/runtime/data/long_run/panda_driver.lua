-- The built-in kinematic simulation: it keeps each joint within its limits.
return {type = "itasc::SimulationDriver", robot = "panda", period = 0.01}
