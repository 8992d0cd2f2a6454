# C++ benchmarks (make bench runs them through benchmarks/run.py; they are not tests).
add_executable(seapkm_bench bench_seapkm.cpp)
target_link_libraries(seapkm_bench PRIVATE seapkm)
# the "%.17g" formatter of results.csv against std::to_chars (docs/performance.md "End to end")
add_executable(seapkm_bench_format_g17 bench_format_g17.cpp)
target_link_libraries(seapkm_bench_format_g17 PRIVATE seapkm)
