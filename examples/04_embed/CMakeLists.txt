# The engine inside your own program: built against an installed itasc (find_package).
cmake_minimum_required(VERSION 3.25)
project(itasc_embed LANGUAGES CXX)
find_package(itasc 0.1 REQUIRED)
add_executable(embed embed.cpp)
target_compile_features(embed PRIVATE cxx_std_20)
target_link_libraries(embed PRIVATE itasc::itasc)
