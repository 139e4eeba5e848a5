# Hostile input against the real `itasc` (issue 20). One executable per engineer's classes, so the
# files stay separate: sandbox's (files, hangs, messages) below.
itasc_add_test(test_security_sandbox
  SOURCES hostile.cpp test_host_files.cpp test_budgets.cpp test_messages.cpp
  LIBS itasc_core)
add_dependencies(test_security_sandbox itasc)
