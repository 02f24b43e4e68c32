# Benchmark folders, one per module (merged by union across branches).
add_subdirectory(store)
add_subdirectory(tracker)
