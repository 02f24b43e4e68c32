# Sources of persuade::filter, one per line (merged by union across branches).
list(APPEND FILTER_SOURCES src/curvature_change.cpp)
list(APPEND FILTER_SOURCES src/roi.cpp)
list(APPEND FILTER_SOURCES src/distance_field.cpp)
list(APPEND FILTER_SOURCES src/bilateral.cpp)
list(APPEND FILTER_SOURCES src/persuasion.cpp)
list(APPEND FILTER_SOURCES src/computed_map.cpp)
