# Sources of persuade::analysis, one per line (merged by union across branches).
list(APPEND ANALYSIS_SOURCES src/gaze_io.cpp)
list(APPEND ANALYSIS_SOURCES src/fixations.cpp)
list(APPEND ANALYSIS_SOURCES src/roi.cpp)
list(APPEND ANALYSIS_SOURCES src/trial_metrics.cpp)
