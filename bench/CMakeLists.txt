add_executable(emovae_bench_ops bench_ops.cpp)
target_link_libraries(emovae_bench_ops PRIVATE emovae_nn benchmark::benchmark)
