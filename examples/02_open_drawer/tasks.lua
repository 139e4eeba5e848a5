-- The tasks (listing 3 of the paper, completed). pull_drawer_handle constrains the cylindrical
-- coordinates of a virtual kinematic chain between the drawer handle and the gripper (reach and
-- grasp); open_drawer the Cartesian coordinates of the gripper in the cupboard's frame (pull);
-- avoid_joint_limits and keep_joint_config are joint-space tasks and have no VKC.
my_tasks = tasks{
  Task{
    name = "pull_drawer_handle",
    dsl_version = '0.1',
    uri = 'be.kuleuven.mech.rob.task.pull_handle',
    vkc = VKC{
      type= "iTaSC::VKC_sixDof",
      package="sixDof_pff",
      config={
        "file://VKC_sixDof.cpf" ,
        {chain={"TransZ", "RotZ", "TransX", "RotX", "RotY", "RotZ"}}}},
    cc = CC{type="iTaSC::CC_sixDof_pff",
      package="sixDof_pff",
      config={"file://CC_sixDof_pff.cpf"}},
    fsm = FSM{
      fsm = "file://sixDof_pff_supervisor.lua"}},
  Task{
    name = "open_drawer",
    dsl_version = '0.1',
    uri = 'be.kuleuven.mech.rob.task.open_drawer',
    vkc = VKC{
      type= "iTaSC::VKC_sixDof",
      package="sixDof_pff",
      config={
        "file://VKC_sixDof.cpf" ,
        {chain={"TransX", "TransY", "TransZ", "RotX", "RotY", "RotZ"}}}},
    cc = CC{type="iTaSC::CC_sixDof_pff",
      package="sixDof_pff",
      config={"file://CC_sixDof_pff.cpf", {Kp = 5.0, position_tolerance = 0.002}}}},
  Task{
    name = "avoid_joint_limits",
    dsl_version = '0.1',
    uri = 'be.kuleuven.mech.rob.task.joint_limits',
    cc = CC{
      type = "itasc::JointLimitAvoidance",
      package = "joint_limits",
      config = {{margin = 0.15, Kp = 2.0}}}},
  Task{
    name = "keep_joint_config",
    dsl_version = '0.1',
    uri = 'be.kuleuven.mech.rob.task.keep_jnt_cfg',
    cc = CC{
      type = "iTaSC::CC_PDFJoints",
      package = "joint_motion",
      config = {"file://CC_PDFJoints.cpf"} },
    fsm = FSM{
      fsm = "file://jnt_config_supervisor.lua"}}}
