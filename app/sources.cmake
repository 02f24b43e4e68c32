# Sources of the persuade executable: main, CLI wiring and one file per
# command group. Listed by hand.
target_sources(persuade PRIVATE main.cpp cli_support.cpp commands_version.cpp)
target_sources(persuade PRIVATE commands_filter.cpp)
target_sources(persuade PRIVATE commands_mesh.cpp)
target_sources(persuade PRIVATE commands_saliency.cpp)
