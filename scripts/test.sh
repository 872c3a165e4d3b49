#!/usr/bin/env bash
# Quick start, part 2: install, build, run the whole test suite (ctest prints its summary).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh test
# Everything the build, ctest and the fuzz run use, each missing thing named (issue 20).
scripts/check-deps.sh test
scripts/build.sh
set +e
ctest --test-dir build --output-on-failure -j"$(nproc)"
ctest_rc=$?
set -e
# libFuzzer on the scene and sweep parsers, a bounded time per target (issue 6).
scripts/fuzz.sh "${FUZZ_SECONDS:-20}"
exit "$ctest_rc"
