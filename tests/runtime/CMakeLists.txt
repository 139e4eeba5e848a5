itasc_add_test(test_runtime
  SOURCES test_properties.cpp test_components.cpp test_engine.cpp test_open_drawer.cpp
          test_run_regression.cpp
  LIBS itasc_runtime)

# Smoothness, acceleration limits and faults of whole runs, judged from their logs (issue 21);
# poses checked against Orocos KDL.
itasc_add_test(test_motion
  SOURCES test_motion.cpp test_long_run.cpp
  LIBS itasc_runtime PkgConfig::KDL KDL::kdl_parser)

# Faults at run time (issue 21): `itasc run` of models whose driver, generator, controller,
# solver or statechart goes wrong, judged from the log, the output and the exit status.
# itasc_faulty is the command line with fault-injecting component types built in (test only).
add_executable(itasc_faulty fault_cli_types.cpp fault_types.cpp)
target_link_libraries(itasc_faulty PRIVATE itasc_cli_objects)
itasc_add_test(test_faults
  SOURCES test_faults.cpp test_faults_check.cpp fault_types.cpp
  LIBS itasc_runtime)
add_dependencies(test_faults itasc_faulty)
target_compile_definitions(test_faults PRIVATE ITASC_FAULTY="$<TARGET_FILE:itasc_faulty>")

# The measured wrench input, the impedance and admittance controllers, the simulation's scripted
# person and the drawer's pull swapped to impedance (issues 15 and 22).
itasc_add_test(test_compliance
  SOURCES test_compliance.cpp test_comanipulation.cpp
  LIBS itasc_runtime)

# The tracing application (issue 14): its component types, the youBot laser example's acceptance
# from its log, the drawer on another robot, and the model-line counting script.
itasc_add_test(test_tracing
  SOURCES test_tracing_components.cpp test_model_lines.cpp test_laser_tracing.cpp
          test_robot_swap.cpp
  LIBS itasc_runtime)
