-- The tasks (listing 3 of the paper). pull_drawer_handle constrains the cylindrical coordinates
-- of a virtual kinematic chain between the drawer handle and the gripper; keep_joint_config is a
-- joint-space task and has no VKC.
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
    name = "keep_joint_config",
    dsl_version = '0.1',
    uri = 'be.kuleuven.mech.rob.task.keep_jnt_cfg',
    cc = CC{
      type = "iTaSC::CC_PDFJoints",
      package = "joint_motion",
      config = {"file://CC_PDFJoints.cpf"} },
    fsm = FSM{
      fsm = "file://jnt_config_supervisor.lua"}}}
