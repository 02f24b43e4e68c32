persuade_test(app_tests
  SOURCES cli_test.cpp
  LIBS persuade::core
  LABELS app)
