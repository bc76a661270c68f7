find_package(benchmark REQUIRED)
# Built by make bench, not by make test.
add_executable(gmdem_bench EXCLUDE_FROM_ALL step_bench.cpp)
target_link_libraries(gmdem_bench PRIVATE gmdem_engine benchmark::benchmark gmdem_warnings)
