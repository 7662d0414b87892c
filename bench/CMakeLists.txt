find_package(benchmark REQUIRED CONFIG)
add_executable(bench_dynamics bench_dynamics.cpp)
target_link_libraries(bench_dynamics PRIVATE simplan_core benchmark::benchmark)
target_compile_definitions(bench_dynamics PRIVATE SIMPLAN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
