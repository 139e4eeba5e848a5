add_library(itasc_codegen
  cpp.cpp
  deployment.cpp
  dot.cpp
  generate.cpp
  orocos.cpp
  orocos_script.cpp
  ros.cpp)
# Generators read deployment facts with the runtime's readers (properties, URDFs, statecharts).
target_link_libraries(itasc_codegen PUBLIC itasc_runtime itasc_model itasc_fsm itasc_kinematics)
