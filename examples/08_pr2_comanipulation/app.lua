-- Human-robot comanipulation with a PR2 (the second application of the paper's Table I): the
-- robot takes a tray with both hands and carries it together with a person, moving it where
-- the person pushes it, then puts it down. Our task specification (README.md):
--   reach_left/right  each gripper onto its handle (Cartesian VKC handle -> gripper, P + FF)
--   hold_grasp        the two grippers' relative pose, held as it was at the grasp (a task
--                     between two frames of the one robot)
--   follow_person     the right gripper, and with it the tray, in the robot's base frame:
--                     admittance to the person's wrench (the driver's scripted person)
--   place_tray        the same coordinates, lowered 3 cm once the person let go
--   look_at_tray      the head's x axis through the tray's centre (two angles of a spherical
--                     VKC constrained, the other four weightless)
--   avoid_joint_limits, keep_posture  below them
local I = Rotation{X_x=1, Y_x=0, Z_x=0, X_y=0, Y_y=1, Z_y=0, X_z=0, Y_z=0, Z_z=1}
local xyz = {"TransX", "TransY", "TransZ", "RotX", "RotY", "RotZ"}
local zero, naxes, fixed = {0, 0, 0, 0, 0, 0}, "trajectory_generators::nAxesGeneratorPos", "trajectory_generators::SimpleGenerator6D"
local function task(name, cc, config, chain)
  return Task{name = name, cc = CC{type = cc, config = {config}}, vkc = chain and VKC{type = "iTaSC::VKC_sixDof", config = {{chain = chain}}}}
end
local function pff(name, chain) return task(name, "iTaSC::CC_sixDof_pff", {Kp = 5}, chain or xyz) end
-- A task's setting: o1 and o2, or (none given) the pr2's joints.
local function at(name, priority, o1, o2) return TaskSetting{task = name, priority = priority, o1 = o1, o2 = o2, robot = not o1 and "pr2" or nil} end
local function gen(name, type, config) return SetpointGenerator{name = name .. "_gen", type = type, config = {config}, task = name} end
local reach = {max_vel = {0.1, 0.1, 0.1, 0.5, 0.5, 0.5}, max_acc = 0.5, target = zero}

return Application{
  name = "pr2_comanipulation",
  fsm = FSM{fsm = "file://app_fsm.lua"},
  setpoint_generators = {
    gen("reach_left", naxes, reach), gen("reach_right", naxes, reach),
    gen("hold_grasp", naxes, {max_vel = 0.1, max_acc = 0.5, relative = true, target = zero}),
    gen("place_tray", naxes, {max_vel = 0.05, max_acc = 0.1, relative = true, target = {0, 0, -0.03, 0, 0, 0}}),
    gen("look_at_tray", fixed, {setpoint = zero}),
    gen("keep_posture", fixed, {setpoint = {0.2, 0, 0.9, 0, -1.3, 0, -0.3, 0, 0, 0.9, 0, -1.3, 0, -0.3, 0, 0, 0.7}})},
  drivers = {Driver{name = "pr2_driver", file = "file://pr2driver.lua", robot = "pr2"}},
  itasc = iTASC{
    name = "comanipulation",
    fsm = FSM{fsm = "file://itasc_fsm.lua"},
    robots = {Robot{name = "pr2", type = "iTaSC::pr2Robot", config = {{joint_weights = {torso_lift_joint = 1e5}}}}},
    objects = {Object{name = "tray", type = "itasc::Tray"}},
    scene = {SceneElement{robot = "pr2", location = Frame{M = I, p = Vector{X = 0, Y = 0, Z = 0}}},
             SceneElement{object = "tray", location = Frame{M = I, p = Vector{X = 0.9, Y = 0, Z = 0.715}}}},
    task_settings = {
      at("reach_left", 1, "tray.left_handle", "pr2.l_gripper_tool_frame"), at("reach_right", 1, "tray.right_handle", "pr2.r_gripper_tool_frame"),
      at("hold_grasp", 1, "pr2.r_gripper_tool_frame", "pr2.l_gripper_tool_frame"),
      at("follow_person", 1, "pr2.base_link", "pr2.r_gripper_tool_frame"), at("place_tray", 1, "pr2.base_link", "pr2.r_gripper_tool_frame"),
      at("look_at_tray", 1, "pr2.head_plate_frame", "tray.tray"), at("avoid_joint_limits", 2), at("keep_posture", 3)},
    -- HQP: the torso's 0.013 m/s is a bound of its own (WDLS's uniform scaling slows it all).
    solver = Solver{name = "solver", type = "itasc::HQPVelSolver"},
    tasks = tasks{
      pff("reach_left"), pff("reach_right"), pff("hold_grasp"), pff("place_tray"),
      task("follow_person", "itasc::CC_admittance", {gain = {0.004, 0.004, 0.004, 0, 0, 0}, dead_band = 3, max_vel = 0.1, idle_time = 2}, xyz),
      task("look_at_tray", "iTaSC::CC_sixDof_pff", {Kp = 5, W = {1, 1, 0, 0, 0, 0}}, {"RotZ", "RotY", "TransX", "RotX", "RotY", "RotZ"}),
      task("avoid_joint_limits", "itasc::JointLimitAvoidance", {margin = 0.1}),
      task("keep_posture", "iTaSC::CC_PDFJoints", {Kp = 0.5})}}}
