-- Driver of the pr2: the built-in kinematic simulation integrates the commanded joint
-- velocities and reports the joint positions back. The initial configuration has the right arm
-- bent in front of the robot, the gripper near the drawer handle height.
return {
  type = "itasc::SimulationDriver",
  robot = "pr2",
  period = 0.01,  -- s, the control rate of the loop (100 Hz)
  initial_positions = {
    torso_lift_joint = 0.15,
    r_shoulder_pan_joint = -0.3,
    r_shoulder_lift_joint = 0.2,
    r_upper_arm_roll_joint = -1.0,
    r_elbow_flex_joint = -1.2,
    r_forearm_roll_joint = 0.0,
    r_wrist_flex_joint = -0.6,
    r_wrist_roll_joint = 0.0,
  },
}
