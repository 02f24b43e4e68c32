# Benchmark folders, one per module (merged by union across branches).
add_subdirectory(filter_persuasion)
add_subdirectory(store)
add_subdirectory(filter_core)
add_subdirectory(analysis_gaze)
add_subdirectory(stimulus)
add_subdirectory(tracker)
add_subdirectory(demo)
