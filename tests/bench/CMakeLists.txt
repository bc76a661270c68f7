find_package(benchmark REQUIRED)
add_executable(gmdem_bench step_bench.cpp)
target_link_libraries(gmdem_bench PRIVATE gmdem_engine benchmark::benchmark gmdem_warnings)
