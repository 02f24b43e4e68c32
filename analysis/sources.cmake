# Sources of persuade::analysis, one per line (merged by union across branches).
list(APPEND ANALYSIS_SOURCES src/synthetic_images.cpp)
list(APPEND ANALYSIS_SOURCES src/synthetic_study.cpp)
