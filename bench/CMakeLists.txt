# Benchmarks (Google Benchmark or drivers printing figures). Not run by CI's
# test stage; see docs/benchmarks.md for how to run them.
find_package(benchmark REQUIRED)
include(modules.cmake)
