# Sources of persuade::analysis, one per line (merged by union across branches).
list(APPEND ANALYSIS_SOURCES src/synthetic_images.cpp)
list(APPEND ANALYSIS_SOURCES src/synthetic_study.cpp)
list(APPEND ANALYSIS_SOURCES src/figures.cpp)
list(APPEND ANALYSIS_SOURCES src/trials_table.cpp)
list(APPEND ANALYSIS_SOURCES src/paper_tables.cpp)
list(APPEND ANALYSIS_SOURCES src/report_format.cpp)
list(APPEND ANALYSIS_SOURCES src/report.cpp)
list(APPEND ANALYSIS_SOURCES src/demo.cpp)
