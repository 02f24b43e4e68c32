# Sources of persuade::filter, one per line (merged by union across branches).
list(APPEND FILTER_SOURCES src/mesh_io.cpp)
list(APPEND FILTER_SOURCES src/mesh_check.cpp)
list(APPEND FILTER_SOURCES src/normals.cpp)
list(APPEND FILTER_SOURCES src/curvature.cpp)
list(APPEND FILTER_SOURCES src/neighbors.cpp)
list(APPEND FILTER_SOURCES src/subdivision.cpp)
list(APPEND FILTER_SOURCES src/procedural.cpp)
