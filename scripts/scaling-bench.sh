#!/usr/bin/env bash
# The cost per particle-step against N and threads (issue 19; docs/performance.md "Threads and the AVX2
# loop"): dilatancy-bench for every N in NS and T in THREADS, μ = MU, one JSON line a run in
# OUT/scaling.jsonl, and a table of ns per particle-step (median of REPEATS), the speed-up of
# each T over one thread, the preparation's seconds and the peak memory per disk. Each N is one
# preparation timed on every T in turn, repeat by repeat (--threads the largest, --also-threads
# the rest), and the speed-up is the median over the rounds of one thread's time over T's in
# the same round: on a shared machine a slow spell then falls on both.
#   NS="4000 16000 64000 256000 1000000"  THREADS="1 2"  MU=1  REPEATS=3
#   STEPS: timed steps a repeat (default: 4e8 particle-steps / N, at least 200)
#   RELAX: the preparation's relaxation cap for N >= 256000 (default 20000)
#   PACKINGS: a folder to keep each N >= 256000 preparation in (dilatancy-bench --packing), so a
#     second run skips it (the 10^6 one takes ~15 min on two threads)
#   GAMMA: the preparation's strain amplitude for N >= 256000 (default 0.01: under 0.1 a
#     20000-step relaxation left 256000 unstable)
#   WARMUP: steps before the timed ones (default 100; a kept large packing rings for a while
#     after the fast cycle: 20000 lets it settle)
#   BIN=build/bin  OUT=build/scaling
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${BIN:-build/bin}"
out="${OUT:-build/scaling}"
ns="${NS:-4000 16000 64000 256000 1000000}"
threads="${THREADS:-1 2}"
mu="${MU:-1}"
repeats="${REPEATS:-3}"
mkdir -p "$out"
: >"$out/scaling.jsonl"
for n in $ns; do
  steps="${STEPS:-$(( 400000000 / n > 200 ? 400000000 / n : 200 ))}"
  relax=()
  if (( n >= 256000 )); then
    relax=(--relax-max-steps "${RELAX:-20000}" --gamma "${GAMMA:-0.01}")
    if [[ -n "${PACKINGS:-}" ]]; then
      mkdir -p "$PACKINGS"
      relax+=(--packing "$PACKINGS/n$n-mu$mu-relax${RELAX:-20000}-gamma${GAMMA:-0.01}.ckpt")
    fi
  fi
  sorted=($(printf '%s\n' $threads | sort -rn))
  also=()
  for t in "${sorted[@]:1}"; do also+=(--also-threads "$t"); done
  echo "scaling-bench: N = $n, threads ${sorted[*]} in turn, $steps steps x $repeats" >&2
  "$bin/dilatancy-bench" --n "$n" --steps "$steps" --warmup "${WARMUP:-100}" --repeats "$repeats" --mu "$mu" \
    --threads "${sorted[0]}" "${also[@]}" "${relax[@]}" 2>/dev/null |
    python3 -c 'import json,sys; d=json.load(sys.stdin)
for c in d["cases"]: c["pair_loop"]=d["pair_loop"]; print(json.dumps(c))' \
    >>"$out/scaling.jsonl"
done
python3 - "$out/scaling.jsonl" <<'EOF'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
one = {r["n"]: r["ns_per_particle_step_all"] for r in rows if r["threads"] == 1}
def median(v):
    v = sorted(v)
    return v[len(v) // 2] if len(v) % 2 else 0.5 * (v[len(v) // 2 - 1] + v[len(v) // 2])
print("| N | threads (used) | ns per particle-step | speed-up | rebuilds | preparation s | relaxation steps | peak MB | bytes a disk |")
print("|---|---|---|---|---|---|---|---|---|")
for r in rows:
    base = one.get(r["n"])
    up = "%.2f×" % median([a / b for a, b in zip(base, r["ns_per_particle_step_all"])]) if base and r["threads"] > 1 else ""
    print("| %d | %d (%d) | %.1f | %s | %d | %.0f | %d | %.0f | %.0f |" % (
        r["n"], r["threads"], r["threads_used"], r["ns_per_particle_step"], up, r["neighbor_rebuilds"],
        r["preparation_s"], r["relaxation_steps"], r["peak_rss_mb"], r["peak_rss_bytes_per_disk"]))
EOF
