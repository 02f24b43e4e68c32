#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz with clang (into build-fuzz, or
# $PERSUADE_FUZZ_BUILD_DIR) and runs each for SECONDS (default 5) from its
# seed corpus tests/fuzz/corpus/<target>/, with ASan + UBSan.
#
#   scripts/fuzz.sh [SECONDS] [TARGET...]     e.g. scripts/fuzz.sh 300 mesh_ply store
#
# New interesting inputs go to a temporary folder (the seed corpus is not
# changed); a crashing input is kept in build-fuzz/fuzz-artifacts/<target>/
# and the script exits 1 - add it to tests/fuzz/corpus/<target>/ once fixed,
# where the fuzz_replay_<target> ctest replays it for good.
# Prints per target: executions, executions/s, new inputs, crashes.
# Exits 3 (and builds nothing) when no clang with libFuzzer is installed.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${PERSUADE_FUZZ_BUILD_DIR:-$root/build-fuzz}"
jobs="${PERSUADE_JOBS:-$(nproc)}"
seconds="${1:-5}"
shift || true

cxx="$(command -v clang++-14 || command -v clang++ || true)"
cc="$(command -v clang-14 || command -v clang || true)"
if [ -z "$cxx" ] || ! echo 'extern "C" int LLVMFuzzerTestOneInput(const char*, unsigned long) { return 0; }' |
    "$cxx" -x c++ -fsanitize=fuzzer - -o /dev/null 2>/dev/null; then
  echo "fuzz: no clang with libFuzzer (install clang-14 and libclang-rt-14-dev); skipped"
  exit 3
fi

targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for dir in "$root"/tests/fuzz/corpus/*/; do targets+=("$(basename "$dir")"); done
fi

generator=()
command -v ninja >/dev/null 2>&1 && generator=(-G Ninja)
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S "$root" -B "$build" "${generator[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_C_COMPILER="$cc" -DPERSUADE_FUZZ=ON \
    -DPERSUADE_BUILD_BENCH=OFF >/dev/null
fi
cmake --build "$build" -j "$jobs" --target "${targets[@]/#/fuzz_}"

work="$(mktemp -d /tmp/persuade-fuzz-XXXXXX)"
trap 'rm -rf "$work"' EXIT
artifacts="$build/fuzz-artifacts"
status=0
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
printf '%-10s %12s %10s %6s %8s\n' target executions exec/s new crashes
for t in "${targets[@]}"; do
  mkdir -p "$work/$t/new" "$artifacts/$t"
  log="$work/$t/log"
  result=0
  # -rss_limit_mb / -malloc_limit_mb: a reader asked for 4 GB by a header
  # counts as a finding (it should refuse the header instead).
  "$build/tests/fuzz/fuzz_$t" -max_total_time="$seconds" -print_final_stats=1 \
    -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=1024 -artifact_prefix="$artifacts/$t/" \
    "$work/$t/new" "$root/tests/fuzz/corpus/$t" >"$log" 2>&1 || result=$?
  runs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)"
  rate="$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)"
  added="$(sed -n 's/^stat::new_units_added: *//p' "$log" | tail -1)"
  crashes=0
  if [ "$result" -ne 0 ]; then
    crashes=1
    status=1
  fi
  printf '%-10s %12s %10s %6s %8s\n' "$t" "${runs:-?}" "${rate:-?}" "${added:-?}" "$crashes"
  if [ "$result" -ne 0 ]; then
    grep -E "ERROR|fuzz invariant|error does not name|SUMMARY|artifact|Test unit written" "$log" | head -20
    echo "   (whole log: $artifacts/$t/last.log)"
    cp "$log" "$artifacts/$t/last.log"
  fi
done
exit $status
