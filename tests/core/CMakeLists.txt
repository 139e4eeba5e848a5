itasc_add_test(test_core SOURCES test_diagnostic.cpp test_files.cpp test_suggest.cpp LIBS itasc_core)
