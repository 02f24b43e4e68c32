# Fault injection from outside the process across many seeds
# (docs/reliability.md): SIGKILL + --resume, full disk, corrupted stores.
add_executable(fault_bench fault_bench.cpp)
target_link_libraries(fault_bench PRIVATE persuade_test_meshes persuade::protocols
  persuade::stimulus persuade::filter persuade::store persuade::core persuade_warnings)
target_compile_definitions(fault_bench PRIVATE PERSUADE_EXE="$<TARGET_FILE:persuade>")
add_dependencies(fault_bench persuade)
# The CI version: three seeds of each fault.
add_test(NAME fault_bench_short COMMAND fault_bench --seeds 3)
set_tests_properties(fault_bench_short PROPERTIES LABELS "faults;timing" TIMEOUT 900)
