# Sources of persuade::analysis, one per line (merged by union across branches).
list(APPEND ANALYSIS_SOURCES src/table.cpp)
list(APPEND ANALYSIS_SOURCES src/stats_numeric.cpp)
list(APPEND ANALYSIS_SOURCES src/ttest.cpp)
list(APPEND ANALYSIS_SOURCES src/correction.cpp)
list(APPEND ANALYSIS_SOURCES src/power.cpp)
list(APPEND ANALYSIS_SOURCES src/anova.cpp)
