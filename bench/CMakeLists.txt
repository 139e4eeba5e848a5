find_package(benchmark REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)  # bench_lsp.cpp speaks JSON-RPC to lsp::Server
# DART (a second kinematics peer, bench_kinematics.cpp): only the core library and its URDF
# loader (components dart + utils-urdf), not the collision, GUI or optimizer components.
find_package(DART 6.12 REQUIRED COMPONENTS utils-urdf CONFIG)
# One benchmark program; each layer adds its bench_<layer>.cpp here.
file(GLOB ITASC_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
add_executable(itasc_bench main.cpp scaling_report.cpp synthetic.cpp ${ITASC_BENCH_SOURCES})
# The benchmarks run the examples of the source tree.
target_compile_definitions(itasc_bench PRIVATE ITASC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(itasc_bench PRIVATE benchmark::benchmark PkgConfig::KDL KDL::kdl_parser Eigen3::Eigen
                      nlohmann_json::nlohmann_json dart dart-utils-urdf)
foreach(layer IN LISTS ITASC_LAYERS)
  target_link_libraries(itasc_bench PRIVATE itasc_${layer})
endforeach()
# MujocoDrawer/* runs the drawer on itasc::MujocoDriver, which registers itself when linked whole.
target_link_libraries(itasc_bench PRIVATE "$<LINK_LIBRARY:WHOLE_ARCHIVE,itasc_mujoco>")

# itasc_bench_memory: one deployment under the tests' allocation counter (its own process, so
# that the counter's malloc wrappers never touch the timed cases); Memory/* runs it and `itasc run`.
add_executable(itasc_bench_memory memory.cpp ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp)
target_include_directories(itasc_bench_memory PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(itasc_bench_memory PRIVATE itasc_runtime)
target_link_options(itasc_bench_memory PRIVATE -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc)
target_compile_definitions(itasc_bench PRIVATE ITASC_BINARY="$<TARGET_FILE:itasc>"
                           ITASC_BENCH_MEMORY="$<TARGET_FILE:itasc_bench_memory>")
add_dependencies(itasc_bench itasc itasc_bench_memory)
