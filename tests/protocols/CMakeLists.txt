persuade_test(protocols_tests
  SOURCES
    protocol_test.cpp
    orders_test.cpp
  LIBS persuade::protocols
  LABELS protocols)
target_compile_definitions(protocols_tests PRIVATE
  PERSUADE_PROTOCOLS_DIR="${PROJECT_SOURCE_DIR}/protocols")

persuade_test(protocols_session_tests
  SOURCES session_test.cpp
  LIBS persuade::protocols persuade::store persuade::analysis persuade::stimulus
    persuade::tracker persuade_test_x_display
  LABELS "protocols;window")

persuade_test(protocols_realtime_tests
  SOURCES realtime_session_test.cpp
  LIBS persuade::protocols persuade::store persuade::stimulus persuade::tracker
  LABELS "protocols;timing")

persuade_test(protocols_stimuli_tests
  SOURCES stimuli_evidence_test.cpp
  LIBS persuade::protocols persuade::stimulus
  LABELS "protocols;gl")
target_compile_definitions(protocols_stimuli_tests PRIVATE
  PERSUADE_PROTOCOLS_DIR="${PROJECT_SOURCE_DIR}/protocols")
