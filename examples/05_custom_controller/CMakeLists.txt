# A constraint controller of your own, registered beside the built-in types (find_package).
cmake_minimum_required(VERSION 3.25)
project(itasc_custom_controller LANGUAGES CXX)
find_package(itasc 0.1 REQUIRED)
add_executable(custom_controller custom_controller.cpp)
target_compile_features(custom_controller PRIVATE cxx_std_20)
target_link_libraries(custom_controller PRIVATE itasc::itasc)
