-- Driver of the pr2: the built-in kinematic simulation integrates the commanded joint
-- velocities within the joint limits and moves the drawer while a gripper holds its handle.
-- Both arms start bent in front of the body, mirror images of each other, so that either can
-- open the drawer (the left-arm variant of itasc.lua uses the left one).
return {
  type = "itasc::SimulationDriver",
  robot = "pr2",
  grasp_distance = 0.005,  -- m: e_grasp closes the gripper only this close to the handle
  initial_positions = {
    torso_lift_joint = 0.25,
    r_shoulder_pan_joint = -0.2,
    r_shoulder_lift_joint = 0.3,
    r_upper_arm_roll_joint = -1.0,
    r_elbow_flex_joint = -1.4,
    r_forearm_roll_joint = 1.0,
    r_wrist_flex_joint = -0.9,
    r_wrist_roll_joint = 0.0,
    l_shoulder_pan_joint = 0.2,
    l_shoulder_lift_joint = 0.3,
    l_upper_arm_roll_joint = 1.0,
    l_elbow_flex_joint = -1.4,
    l_forearm_roll_joint = -1.0,
    l_wrist_flex_joint = -0.9,
    l_wrist_roll_joint = 0.0,
    head_pan_joint = 0.0,
    head_tilt_joint = 0.5,
  },
}
