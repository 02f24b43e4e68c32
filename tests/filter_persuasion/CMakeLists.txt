persuade_test(filter_persuasion_tests
  SOURCES
    curvature_change_test.cpp
    distance_field_test.cpp
    roi_test.cpp
    persuasion_test.cpp
  LIBS persuade::filter
  LABELS filter)
