persuade_test(protocols_tests
  SOURCES
    protocol_test.cpp
    orders_test.cpp
  LIBS persuade::protocols
  LABELS protocols)
target_compile_definitions(protocols_tests PRIVATE
  PERSUADE_PROTOCOLS_DIR="${PROJECT_SOURCE_DIR}/protocols")
