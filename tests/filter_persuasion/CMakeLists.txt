find_package(nlohmann_json REQUIRED)
persuade_test(filter_persuasion_tests
  SOURCES
    curvature_change_test.cpp
    distance_field_test.cpp
    roi_test.cpp
    persuasion_test.cpp
    filter_command_test.cpp
  LIBS persuade::filter nlohmann_json::nlohmann_json
  LABELS filter)
