#!/usr/bin/env bash
# README command 2: install what is missing, build, and run the whole test
# suite. Prints how long each stage took. Exits non-zero if any test fails.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${PERSUADE_BUILD_DIR:-$root/build}"
jobs="${PERSUADE_JOBS:-$(nproc)}"

declare -a stage_names=() stage_seconds=()
stage() {  # stage NAME COMMAND...
  local name=$1; shift
  local start=$SECONDS
  echo "== $name"
  local status=0
  "$@" || status=$?
  stage_names+=("$name"); stage_seconds+=($((SECONDS - start)))
  echo "== $name: $((SECONDS - start)) s (exit $status)"
  return $status
}
summary() {
  echo "== stage times"
  for i in "${!stage_names[@]}"; do printf '   %-28s %6d s\n' "${stage_names[$i]}" "${stage_seconds[$i]}"; done
}
trap summary EXIT

stage "dependencies" "$root/scripts/deps.sh"
stage "build" "$root/scripts/build.sh"
# Window tests run under a private Xvfb display when none is available.
run_ctest() {  # run_ctest [extra ctest arguments]
  if [ -z "${DISPLAY:-}" ] && command -v xvfb-run >/dev/null 2>&1; then
    xvfb-run -a -s "-screen 0 1280x1024x24" ctest --test-dir "$build" --output-on-failure -j "$jobs" "$@"
  else
    ctest --test-dir "$build" --output-on-failure -j "$jobs" "$@"
  fi
}
stage "tests" run_ctest

# The same suite built with AddressSanitizer + UndefinedBehaviorSanitizer.
# Tests labelled "timing" (real-time pacing and latency) are left out: the
# sanitizers slow the process several-fold. Opt-in for now
# (PERSUADE_SANITIZE_STAGE=1) until the whole suite has been verified clean
# under it; see docs/reliability.md.
sanitize_build() {
  PERSUADE_BUILD_DIR="$build-asan" "$root/scripts/build.sh" -DPERSUADE_SANITIZE=ON -DPERSUADE_BUILD_BENCH=OFF
}
sanitize_tests() {
  local supp="$root/tests/sanitizers/lsan.supp"
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=0"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
  export LSAN_OPTIONS="suppressions=$supp:print_suppressions=0"
  build="$build-asan" run_ctest -LE timing
}
if [ "${PERSUADE_SANITIZE_STAGE:-0}" = 1 ]; then
  stage "sanitizer build" sanitize_build
  stage "sanitizer tests" sanitize_tests
fi
