# The bad-input catalogue (catalogue.tsv): every documented error message of
# every command, its exit status, and no output left behind.
find_package(SQLite3 REQUIRED)
persuade_test(bad_input_tests
  SOURCES bad_input_test.cpp
  LIBS persuade::store persuade::filter SQLite::SQLite3
  LABELS "bad_input;cli")
target_compile_definitions(bad_input_tests PRIVATE
  PERSUADE_BAD_INPUT_CATALOGUE="${CMAKE_CURRENT_SOURCE_DIR}/catalogue.tsv")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS catalogue.tsv)
