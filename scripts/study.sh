#!/usr/bin/env bash
# The accuracy–cost study (issue 7; docs/presets.md, "Presets"): a study sweep run through the service like
# any other. Starts dilatancy-server on a fresh SQLite file (no workers of its own), submits the
# study, prints its estimated cost, starts WORKERS local dilatancy-worker processes, prints the
# progress every POLL_S seconds, then saves the analysis (GET /api/sweeps/{id}/study) as JSON and
# CSV and prints the presets and the cost model's fit. Run from a built tree (scripts/build.sh).
#
#   scripts/study.sh [SPEC]       SPEC: the study sweep's body (default examples/study.json)
#   OUT=build/study               where study.json, study.csv, the database and the logs go
#   WORKERS=2  POLL_S=10          local workers; seconds between progress lines
#   ESTIMATE_ONLY=1               print the estimate and stop before running anything
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/server-lib.sh
spec="${1:-examples/study.json}"
out="${OUT:-build/study}"
workers="${WORKERS:-2}"
poll="${POLL_S:-10}"
bin="${BIN:-build/bin}"
[[ -x "$bin/dilatancy-server" && -x "$bin/dilatancy-worker" ]] || {
  echo "study.sh: $bin/dilatancy-server or dilatancy-worker missing; run scripts/build.sh first" >&2; exit 2; }
[[ -r "$spec" ]] || { echo "study.sh: cannot read the study spec $spec" >&2; exit 2; }
mkdir -p "$out"
db="$out/study.sqlite"
rm -f "$db" "$db-wal" "$db-shm" "$out/port"

"$bin/dilatancy-server" --db "$db" --port 0 --port-file "$out/port" --workers 0 --quiet \
  >"$out/server.log" 2>&1 &
server=$!
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  kill -TERM "$server" 2>/dev/null || true
  wait "$server" 2>/dev/null || true
}
trap cleanup EXIT
trap 'exit 130' INT TERM
wait_for_server "$out/port" "$server" "$out/server.log"

answer=$(curl -sS --fail-with-body -X POST "$url/api/sweeps" -H 'Content-Type: application/json' --data-binary "@$spec") ||
  { echo "study.sh: the server refused $spec: $answer" >&2; exit 2; }
id=$(python3 -c 'import json,sys; print(json.load(sys.stdin)["id"])' <<<"$answer")
python3 -c 'import json,sys
a = json.load(sys.stdin); w = int(sys.argv[1])
print("study sweep %d: %d jobs; estimated %.0f CPU s (%.1f min), %.1f min on %d workers (estimate_cost%s)" % (
    a["id"], a["jobs"], a["estimated_cpu_s"], a["estimated_cpu_s"] / 60, a["estimated_cpu_s"] / 60 / w, w,
    ", every job a measured preset cost" if a["estimate_measured"] else ": the cost model"))' "$workers" <<<"$answer"
[[ "${ESTIMATE_ONLY:-0}" == 1 ]] && exit 0

for k in $(seq 1 "$workers"); do
  "$bin/dilatancy-worker" --server "$url" --id "study-$k" --exit-when-idle --quiet >>"$out/worker-$k.log" 2>&1 &
  pids+=($!)
done
started=$(date +%s)
state=""
while true; do
  summary=$(curl -sS "$url/api/sweeps/$id")
  line=$(python3 -c 'import json,sys
s = json.load(sys.stdin); c = s["counts"]
eta = "" if s["eta_s"] is None else " eta %.0f s (%s)" % (s["eta_s"], s["eta_basis"])
print(s["state"], "%5.1f%%" % (100 * s["progress"]), " ".join("%s %d" % kv for kv in c.items()) + eta)' <<<"$summary")
  echo "$(date -u +%H:%M:%S) sweep $id: $line"
  state=${line%% *}
  [[ "$state" == done || "$state" == failed || "$state" == cancelled ]] && break
  alive=0
  for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
  [[ $alive == 1 ]] || { echo "study.sh: every worker exited with jobs left (see $out/worker-*.log)" >&2; break; }
  sleep "$poll"
done
elapsed=$(( $(date +%s) - started ))

curl -sS --fail-with-body "$url/api/sweeps/$id/study" >"$out/study.json"
curl -sS --fail-with-body "$url/api/sweeps/$id/study.csv" >"$out/study.csv"
python3 - "$out/study.json" "$elapsed" <<'PY'
import json, sys
a = json.load(open(sys.argv[1])); elapsed = int(sys.argv[2])
f = lambda v, fmt="%.3g": "-" if v is None else fmt % v
print("\nstudy finished in %d min %d s wall: %d of %d jobs finished" % (elapsed // 60, elapsed % 60, a["jobs_finished"], a["jobs"]))
print("\npreset      CPU s/job  wall s/job  error of dphi  combined se  significant  max se of dphi")
for p in a["presets"]:
    print("%-10s %10s %11s %14s %12s %12s %15s" % (p["name"], f(p["cpu_s_per_job"]), f(p["wall_s_per_job"]),
          f(p["error"]), f(p["combined_se"]), f(p["significant"], "%s"), f(p["max_delta_phi_se"])))
for kind, fit in a["calibration"].items():
    if fit: print("cost model, %s: %.2f CPU ns per estimated particle-step weighted by cost, %.2f the median of %d jobs" % (
        kind, fit["weighted_ns_per_particle_step"], fit["ns_per_particle_step"], fit["jobs"]))
PY
echo
echo "saved $out/study.json and $out/study.csv (the database: $db)"
[[ "$state" == done ]]
