#!/usr/bin/env bash
# The bits of a build, for comparing two (issue 30: "unchanged: the bits of every existing
# linear-spring run"): phi0, delta_phi (every digit) and the relaxation's steps of four small
# protocol runs, frictionless and frictional, N = 64 and 400. A change that keeps the physics
# bit for bit prints the same four lines from both builds:
#   scripts/bits-probe.sh OLD/bin > old.txt; scripts/bits-probe.sh build/bin > new.txt; diff old.txt new.txt
# Round-off differences grow chaotically, so one differing digit anywhere shows here.
set -euo pipefail
bin="${1:-build/bin}"
for mu in 0 1; do
  for n in 64 400; do
    "$bin/dilatancy-run" --n "$n" --mu "$mu" --pressure 2e-3 --gamma 0.01 --frequency 0.01 --transient_cycles 1 \
      --measured_cycles 1 --samples_per_cycle 20 --growth_steps 1000 --seed 3 --quiet |
      python3 -c 'import json, sys; r = json.load(sys.stdin); print("mu", sys.argv[1], "n", sys.argv[2], repr(r["phi0"]), repr(r["delta_phi"]), r["relaxation"]["steps"])' "$mu" "$n"
  done
done
