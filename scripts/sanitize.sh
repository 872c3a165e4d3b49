#!/usr/bin/env bash
# The whole test suite under AddressSanitizer and UndefinedBehaviorSanitizer (gcc is fine):
# configures and builds build-asan/ with -DDILATANCY_SANITIZE=ON, then runs ctest without the
# web tests (ctest -LE web). Any sanitizer report fails its test: UBSan does not recover, and
# ASan aborts on its first error. Extra arguments go to ctest (e.g. -R cli, -L service).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="$(nproc)"
cmake -S . -B build-asan -DDILATANCY_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build build-asan -j"$jobs"
# detect_leaks: LeakSanitizer too; abort_on_error: a report is a failed test, not a warning.
# Every report is also written under build-asan/sanitizer-logs/: the service tests' server and
# workers are children whose output goes to logs in a temporary folder, and a leak reported as
# one exits may go unnoticed by the test, so any file there fails this script.
logs="$PWD/build-asan/sanitizer-logs"
rm -rf "$logs" && mkdir -p "$logs"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}:log_path=$logs/asan"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}:log_path=$logs/ubsan"
rc=0
ctest --test-dir build-asan -j"$jobs" --output-on-failure -LE web "$@" || rc=$?
reports=("$logs"/*)
if [[ -e "${reports[0]}" ]]; then
  for f in "${reports[@]}"; do
    echo "==== sanitizer report $f" >&2
    cat "$f" >&2
  done
  echo "sanitize: ${#reports[@]} sanitizer report(s) in $logs" >&2
  exit 1
fi
[[ "$rc" -eq 0 ]] && echo "sanitize: all tests passed, no sanitizer reports"
exit "$rc"
