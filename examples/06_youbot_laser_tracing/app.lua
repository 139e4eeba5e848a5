-- The laser tracing application of the iTaSC DSL paper (section VI, Table I): a laser pointer
-- fixed in the youBot's gripper draws a Lissajous figure with its spot on the floor in front of
-- the robot. One VKC from the floor to the laser, TransX TransY RotZ RotX RotY TransZ (TransZ
-- along the beam), has the spot's position on the floor as its first two feature coordinates.
-- (i) reach_start brings the laser over the figure's first point, beam down, on a Cartesian path;
-- (ii) on e_start_tracing, cartesian_tracing constrains the spot alone (distance and angles free)
-- to follow the figure of lissajous.cpf; (iii) after its periods (or on e_stop_tracing) the
-- application stops. The figure (0.6 m x 0.4 m) is larger than the arm covers with the base
-- standing: the base drives, the arm's pitch joints help.
local vkc = VKC{type = "iTaSC::VKC_sixDof", config = {{chain = {"TransX", "TransY", "RotZ", "RotX", "RotY", "TransZ"}}}}
local upright = Rotation{X_x=1, Y_x=0, Z_x=0, X_y=0, Y_y=1, Z_y=0, X_z=0, Y_z=0, Z_z=1}
-- The arm bent forward, the gripper pointing down 0.37 m in front of the base, 0.24 m high.
local bent = {arm_joint_1 = 2.9671, arm_joint_2 = 1.4345, arm_joint_3 = -0.8482, arm_joint_4 = 2.9306, arm_joint_5 = 2.9234}
local function spot(task) return TaskSetting{task = task, weight = 1.0, priority = 1, o1 = "floor.surface", o2 = "youbot.laser"} end
local function joints(task) return TaskSetting{task = task, weight = 1.0, priority = 2, robot = "youbot"} end
return Application{dsl_version = '0.1', name = 'laser_tracing', fsm = FSM{fsm = "file://app_supervisor.lua"},
  setpoint_generators = {
    -- To the figure's first point (centre - A, 0), the laser 0.2 m above it, beam down.
    SetpointGenerator{name = "start_pose_generator", type = "trajectory_generators::CartesianGeneratorPos", task = "reach_start",
      config = {{max_vel = 0.1, max_acc = 0.2, max_rot_vel = 0.5, max_rot_acc = 1.0, target = {-0.3, 0, 0, 0, 0, 0.2}}}},
    SetpointGenerator{name = "lissajous_generator", type = "trajectory_generators::Lissajous", task = "cartesian_tracing", config = {"file://lissajous.cpf"}}},
  itasc = iTASC{dsl_version = '0.1', name = 'laser_tracing_task', fsm = FSM{fsm = "file://itasc_supervisor.lua"},
    -- The laser 5 cm beyond the flange, its z axis back along the arm (the beam leaves along -z).
    robots = {Robot{name = "youbot", type = "itasc::youBot", config = {{initial_configuration = bent,
      frames = {laser = {link = "arm_link_5", xyz = {0, 0, 0.05}, rpy = {0, 3.14159265359, 0}}}}}}},
    -- The floor's frame at the figure's centre, 0.7 m in front of the robot, z up.
    objects = {Object{name = "floor", type = "iTaSC::FixedObject", config = {{frames = {surface = {link = "handle"}}}}}},
    scene = {SceneElement{robot = "youbot", location = Frame{M = upright, p = Vector{X=0, Y=0, Z=0}}},
             SceneElement{object = "floor", location = Frame{M = upright, p = Vector{X=0.7, Y=0, Z=0}}}},
    task_settings = {spot("reach_start"), spot("cartesian_tracing"), joints("hold_joints")},
    solver = Solver{name = "Solver", type = "iTaSC::WDLSPriorVelSolver"}, tasks = {
      Task{name = "reach_start", vkc = vkc, cc = CC{type = "iTaSC::CC_sixDof_pff", config = {{Kp = 2.0}}}},
      Task{name = "cartesian_tracing", vkc = vkc, cc = CC{type = "itasc::CC_partial_pff", config = {{constrained = {"TransX", "TransY"}, Kp = 20.0}}}},
      -- Below the spot: the base's yaw, the arm's turn and the wrist's roll stay still (weight 1).
      Task{name = "hold_joints", cc = CC{type = "iTaSC::CC_PDFJoints", config = {{W = {0, 0, 1, 1, 0, 0, 0, 1}}}}}}}}
