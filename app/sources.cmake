# Sources of the persuade executable: main, CLI wiring and one file per
# command group. Listed by hand.
target_sources(persuade PRIVATE main.cpp cli_support.cpp commands_version.cpp)
target_sources(persuade PRIVATE commands_protocol.cpp)
target_sources(persuade PRIVATE commands_stats.cpp)
target_sources(persuade PRIVATE commands_export.cpp)
target_sources(persuade PRIVATE commands_fixations.cpp)
target_sources(persuade PRIVATE commands_filter.cpp)
target_sources(persuade PRIVATE commands_mesh.cpp)
target_sources(persuade PRIVATE commands_saliency.cpp)
target_sources(persuade PRIVATE commands_stimulus.cpp)
target_sources(persuade PRIVATE commands_store.cpp)
target_sources(persuade PRIVATE commands_analyze.cpp)
target_sources(persuade PRIVATE commands_demo.cpp)
