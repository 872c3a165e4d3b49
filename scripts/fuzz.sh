#!/usr/bin/env bash
# libFuzzer on the scene and sweep parsers (fuzz/, issue 6): scripts/fuzz.sh [seconds per target]
# (default 30). Builds build-fuzz/ with clang (-DDILATANCY_FUZZ=ON: ASan + UBSan + libFuzzer),
# runs each target on a temporary copy of its seed corpus (fuzz/corpus/<target>/, left as it
# is) and exits non-zero on any crash, sanitizer report, unexpected exception, timeout (10 s per
# input) or out-of-memory (2 GiB). A failing input is kept in build-fuzz/artifacts/<target>/;
# reproduce it with build-fuzz/fuzz/fuzz_<target> build-fuzz/artifacts/<target>/crash-...
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-30}"
if ! [[ "$seconds" =~ ^[1-9][0-9]*$ ]]; then
  echo "usage: scripts/fuzz.sh [seconds per target, a positive integer]" >&2
  exit 2
fi

if ! command -v clang++ >/dev/null 2>&1; then
  apt-get update && apt-get install -y clang  # Debian 12: clang 14, libFuzzer included
fi

CC=clang CXX=clang++ cmake -S . -B build-fuzz -DDILATANCY_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DBUILD_TESTING=OFF
cmake --build build-fuzz -j"$(nproc)" --target fuzz_scene fuzz_sweep

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
failed=()
for target in scene sweep; do
  cp -r "fuzz/corpus/$target" "$work/$target"
  artifacts="build-fuzz/artifacts/$target"
  rm -rf "$artifacts" && mkdir -p "$artifacts"
  echo "=== fuzz_$target: $seconds s on $(ls "$work/$target" | wc -l) seed inputs"
  set +e
  "build-fuzz/fuzz/fuzz_$target" "$work/$target" \
    -dict="fuzz/$target.dict" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -artifact_prefix="$artifacts/" -print_final_stats=1 2>&1 | tee "$work/$target.log"
  rc="${PIPESTATUS[0]}"
  set -e
  if [[ "$rc" -ne 0 ]]; then
    failed+=("$target")
    echo "=== fuzz_$target FAILED (exit $rc); inputs kept in $artifacts/:" >&2
    for f in "$artifacts"/*; do
      [[ -f "$f" ]] || continue
      echo "--- $f ($(wc -c <"$f") bytes), hex:" >&2
      od -An -tx1 -v "$f" | tr -d ' \n' | head -c 4000 >&2
      echo >&2
    done
  fi
done

if [[ ${#failed[@]} -gt 0 ]]; then
  echo "fuzz: findings in ${failed[*]}" >&2
  exit 1
fi
echo "fuzz: no findings"
