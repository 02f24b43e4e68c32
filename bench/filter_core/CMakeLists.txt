add_executable(filter_core_bench filter_core_bench.cpp)
target_link_libraries(filter_core_bench PRIVATE persuade::filter benchmark::benchmark persuade_warnings)
target_compile_definitions(filter_core_bench PRIVATE
  PERSUADE_SHARED_DATA_DIR="${PERSUADE_SHARED_DATA}")
