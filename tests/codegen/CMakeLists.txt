itasc_add_test(test_codegen
  SOURCES test_cli.cpp test_dot.cpp test_orocos.cpp
  LIBS itasc_codegen PkgConfig::TINYXML2)
