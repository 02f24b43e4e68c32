# Recording-store figures: write throughput, producer cost, file size per
# hour at 60 Hz. A driver that prints a table (run: build/bench/store/store_bench).
add_executable(store_bench store_bench.cpp)
target_link_libraries(store_bench PRIVATE persuade::store persuade_warnings)
