# Soak: emulator -> pty -> iscan: driver -> recording store, long runs with
# zero loss and flat memory (docs/reliability.md).
add_executable(soak soak.cpp)
target_link_libraries(soak PRIVATE persuade::tracker persuade::store persuade::core persuade_warnings)
# The CI version: 60 s at 60 Hz and 20 s at 2 kHz, accelerated (~11 s wall).
add_test(NAME soak_short COMMAND soak --short)
set_tests_properties(soak_short PROPERTIES LABELS "soak;timing" TIMEOUT 300)
