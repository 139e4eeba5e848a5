-- The kinematic simulation, with a measurement that can be made to go wrong (fault_cycle > 0)
-- and a record of every command it is sent.
return {
  type = "test::FaultyDriver",
  robot = "panda",
  period = 0.01,
  fault_cycle = 0,
  fault_joint = "panda_joint4",
  fault_value = "nan",
  fault_in = "q",
  record = "commands.csv",
}
