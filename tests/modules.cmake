# Test folders, one per module (merged by union across branches).
add_subdirectory(core)
add_subdirectory(app)
add_subdirectory(analysis_report)
add_subdirectory(analysis_stats)
add_subdirectory(analysis_gaze)
