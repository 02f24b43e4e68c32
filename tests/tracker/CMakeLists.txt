persuade_test(tracker_tests
  SOURCES
    iscan_parser_test.cpp
    backends_test.cpp
    calibration_test.cpp
  LIBS persuade::tracker
  LABELS tracker)

# Through real pseudo-terminals: several seconds each (two run 10 s).
persuade_test(tracker_pty_tests
  SOURCES
    iscan_pty_test.cpp
    tracker_cli_test.cpp
  LIBS persuade::tracker
  LABELS "tracker;pty")
