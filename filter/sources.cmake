# Sources of persuade::filter, one per line (merged by union across branches).
list(APPEND FILTER_SOURCES src/curvature_change.cpp)
