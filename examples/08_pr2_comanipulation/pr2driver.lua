-- The built-in simulation; its scripted person pushes the tray (on the right gripper, where
-- follow_person takes the wrench) once both hands hold it: forward, pause, to the left, pause,
-- up, then lets go. Each push: start, end (s after the grasp), fx fy fz (N), mx my mz (N m).
return {type = "itasc::SimulationDriver", robot = "pr2", grasp_distance = 0.005,
  initial_positions = {torso_lift_joint = 0.2, r_shoulder_lift_joint = 0.9, r_elbow_flex_joint = -1.3, r_wrist_flex_joint = -0.3,
    l_shoulder_pan_joint = 0, l_shoulder_lift_joint = 0.9, l_upper_arm_roll_joint = 0, l_elbow_flex_joint = -1.3,
    l_wrist_flex_joint = -0.3, head_tilt_joint = 0.7},
  wrench_frame = "pr2.r_gripper_tool_frame", wrench_start_event = "e_grasped",
  wrench_profile = {1, 2.5, 15, 0, 0, 0, 0, 0,   3.5, 5, 0, 15, 0, 0, 0, 0,   6, 7.5, 0, 0, 15, 0, 0, 0}}
