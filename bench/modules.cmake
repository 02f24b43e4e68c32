# Benchmark folders, one per module (merged by union across branches).
add_subdirectory(filter_persuasion)
add_subdirectory(filter_core)
