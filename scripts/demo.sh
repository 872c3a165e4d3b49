#!/usr/bin/env bash
# Quick start, part 1: install, build, run the main job. For now the main job is a small
# demonstration of the engine: the paper's protocol at N = 1000 with fast cycles (under a
# minute on one core), result JSON on stdout, progress on stderr, snapshot in demo-dump.json.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh >&2  # logs to stderr: stdout carries only the result JSON
scripts/build.sh >&2
build/bin/dilatancy-run --n 1000 --mu 0.1 --pressure 2e-3 --gamma 0.05 --frequency 1e-3 \
  --transient_cycles 2 --measured_cycles 3 --samples_per_cycle 20 --dump demo-dump.json
