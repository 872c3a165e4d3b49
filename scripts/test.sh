#!/usr/bin/env bash
# Quick start, part 2: install, build, run the whole test suite (ctest prints its summary).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh test
scripts/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc)"
