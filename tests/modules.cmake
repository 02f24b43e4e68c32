# Test folders, one per module (merged by union across branches).
add_subdirectory(core)
add_subdirectory(app)
add_subdirectory(protocols)
add_subdirectory(analysis_stats)
add_subdirectory(store)
add_subdirectory(stimulus)
add_subdirectory(filter_core)
add_subdirectory(analysis_gaze)
