# Fixation detection + ROI metrics in memory (Google Benchmark) and the
# end-to-end `persuade fixations` driver on a 10 M-sample TSV.
add_executable(analysis_gaze_bench analysis_gaze_bench.cpp)
target_link_libraries(analysis_gaze_bench PRIVATE persuade::analysis benchmark::benchmark
  persuade_warnings)

add_executable(analysis_gaze_e2e analysis_gaze_e2e.cpp)
target_link_libraries(analysis_gaze_e2e PRIVATE persuade::core persuade_warnings)
target_compile_definitions(analysis_gaze_e2e PRIVATE PERSUADE_EXE="$<TARGET_FILE:persuade>")
add_dependencies(analysis_gaze_e2e persuade)
