# demo_fpr: false-positive rate of the analysis with virtual observers on
# identical images (docs/demo.md). Shares the offline study with tests/demo.
set(PERSUADE_DEMO_TESTS_DIR ${PROJECT_SOURCE_DIR}/tests/demo)
add_executable(demo_fpr demo_fpr.cpp ${PERSUADE_DEMO_TESTS_DIR}/offline_study.cpp
  ${PERSUADE_DEMO_TESTS_DIR}/virtual_observer_factory.cpp)
target_include_directories(demo_fpr PRIVATE ${PERSUADE_DEMO_TESTS_DIR})
target_link_libraries(demo_fpr PRIVATE persuade::protocols persuade::analysis persuade::stimulus
  persuade::tracker persuade_warnings)
