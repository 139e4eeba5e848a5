# What a user of the package relies on: the examples do what their READMEs say.
itasc_add_test(test_package SOURCES test_examples.cpp LIBS itasc_core)
