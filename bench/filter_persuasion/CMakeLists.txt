add_executable(bench_filter_persuasion bench_persuasion.cpp)
target_link_libraries(bench_filter_persuasion PRIVATE persuade::filter benchmark::benchmark
  persuade_warnings)
