# The component registry (itasc_runtime) gives the verifier its catalog of types.
itasc_add_test(test_model SOURCES test_model.cpp test_corpus.cpp test_robust.cpp
  LIBS itasc_model itasc_runtime)
