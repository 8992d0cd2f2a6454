# C++ benchmarks (make bench runs them through benchmarks/run.py; they are not tests).
add_executable(seapkm_bench bench_seapkm.cpp)
target_link_libraries(seapkm_bench PRIVATE seapkm)
