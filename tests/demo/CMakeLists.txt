persuade_test(demo_chain_tests
  SOURCES lockstep_chain_test.cpp
  LIBS persuade::tracker
  LABELS demo)

find_package(nlohmann_json REQUIRED)
persuade_test(demo_cli_tests
  SOURCES demo_cli_test.cpp
  LIBS persuade::store persuade_test_support persuade_test_browser nlohmann_json::nlohmann_json
  LABELS "demo;slow"
  # Whole 4-subject demos (two in one test): several minutes on a busy
  # 2-core machine; 600 s was seen to be too tight there.
  TIMEOUT 1800)
# scripts/test-tools.sh installs it; absent, the test says so and goes on.
target_compile_definitions(demo_cli_tests PRIVATE
  PERSUADE_BIDS_VALIDATOR="${PROJECT_SOURCE_DIR}/.tools/bids-validator/node_modules/.bin/bids-validator")

persuade_test(demo_offline_tests
  SOURCES planted_bias_test.cpp
  LIBS persuade_test_offline_study persuade::protocols persuade::analysis
  LABELS "demo;slow")
