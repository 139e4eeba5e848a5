itasc_add_test(test_meta SOURCES test_meta.cpp LIBS itasc_meta)
