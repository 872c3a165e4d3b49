#!/usr/bin/env bash
# Reproduce the paper (issue 14; docs/reproducing.md "Reproducing the paper"): one campaign through the
# service. Starts dilatancy-server on OUT/campaign.sqlite (kept, so a second run resumes: stored
# results are reused by identity), submits the campaign SPEC, prints its job count and estimated
# cost, brings back an archive of earlier results when IMPORT is set, runs WORKERS local workers
# with progress every POLL_S seconds, then writes the report and the results:
#   OUT/report.json    GET /api/campaigns/{id}/report (the claims with their evidence)
#   OUT/results.json   the result rows (pressure, gamma, mu, seed, delta_phi, ...)
#   OUT/archive.json.gz  every result, to bring back elsewhere (IMPORT=...)
#
#   scripts/campaign.sh [SPEC]    SPEC: a POST /api/campaigns body (default examples/campaign/paper.json:
#                                 the paper's grid at the paper's fidelity)
#   OUT=build/campaign  WORKERS=$(nproc)  POLL_S=30
#   IMPORT=examples/campaign/session.archive.json.gz   results to bring back first
#   URL=http://127.0.0.1:8080     use a running server (and its workers) instead of starting one
#   ESTIMATE_ONLY=1               print the dry run's count and estimate, run nothing
#   WAIT=0                        submit (and import), write what is stored so far, do not wait
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/server-lib.sh
spec="${1:-examples/campaign/paper.json}"
out="${OUT:-build/campaign}"
workers="${WORKERS:-$(nproc)}"
poll="${POLL_S:-30}"
bin="${BIN:-build/bin}"
[[ -r "$spec" ]] || { echo "campaign.sh: cannot read the campaign spec $spec" >&2; exit 2; }
mkdir -p "$out"
pids=()
server=""
cleanup() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  if [[ -n "$server" ]]; then kill -TERM "$server" 2>/dev/null || true; wait "$server" 2>/dev/null || true; fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM

if [[ -n "${URL:-}" ]]; then
  url="$URL"
  workers=0
else
  [[ -x "$bin/dilatancy-server" && -x "$bin/dilatancy-worker" ]] || {
    echo "campaign.sh: $bin/dilatancy-server or dilatancy-worker missing; run scripts/build.sh first" >&2; exit 2; }
  rm -f "$out/port"
  "$bin/dilatancy-server" --db "$out/campaign.sqlite" --port 0 --port-file "$out/port" --workers 0 --quiet \
    >>"$out/server.log" 2>&1 &
  server=$!
  wait_for_server "$out/port" "$server" "$out/server.log"
fi

post() {  # post PATH BODY-FILE-OR-TEXT
  curl -sS --fail-with-body -X POST "$url$1" -H 'Content-Type: application/json' --data-binary "$2"
}
dry=$(python3 -c 'import json,sys; b = json.load(open(sys.argv[1])); b["dry_run"] = True; print(json.dumps(b))' "$spec")
answer=$(post /api/campaigns "$dry") || { echo "campaign.sh: the server refused $spec: $answer" >&2; exit 2; }
python3 -c 'import json,sys
a = json.load(sys.stdin); w = max(int(sys.argv[1]), a["workers"])
print("campaign: %d jobs, %d stored already, %d to run: estimated %.0f CPU s (%.1f h on one core, %.1f h on %d workers; %s)" % (
    a["jobs"], a["reused"], a["to_run"], a["estimated_cpu_s"], a["estimated_cpu_s"] / 3600,
    a["estimated_cpu_s"] / 3600 / w, w, a["estimate_basis"]))' \
  "$workers" <<<"$answer"
[[ "${ESTIMATE_ONLY:-0}" == 1 ]] && exit 0

answer=$(post /api/campaigns "@$spec") || { echo "campaign.sh: the server refused $spec: $answer" >&2; exit 2; }
id=$(python3 -c 'import json,sys; print(json.load(sys.stdin)["id"])' <<<"$answer")
echo "campaign $id: $url/#/campaigns/$id"
if [[ -n "${IMPORT:-}" ]]; then
  python3 scripts/campaign_archive.py import "$url" "$IMPORT" --sweep "$id"
fi

for k in $(seq 1 "$workers"); do
  "$bin/dilatancy-worker" --server "$url" --id "campaign-$k" --exit-when-idle --quiet >>"$out/worker-$k.log" 2>&1 &
  pids+=($!)
done
while [[ "${WAIT:-1}" != 0 ]]; do
  # Whether a worker is alive, asked before the summary is read: a last worker that delivers
  # the last result and exits (--exit-when-idle) between the two is then in that summary
  # (done), not taken for every worker gone with jobs left.
  alive=1
  if [[ $workers -gt 0 ]]; then
    alive=0
    for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
  fi
  summary=$(curl -sS "$url/api/campaigns/$id")
  line=$(python3 -c 'import json,sys
s = json.load(sys.stdin); c = s["counts"]
eta = "" if s["eta_s"] is None else " eta %.0f s (%s)" % (s["eta_s"], s["eta_basis"])
print(s["state"], "%5.1f%%" % (100 * s["progress"]), " ".join("%s %d" % kv for kv in c.items()) + eta)' <<<"$summary")
  echo "$(date -u +%H:%M:%S) campaign $id: $line"
  state=${line%% *}
  [[ "$state" == done || "$state" == failed || "$state" == cancelled ]] && break
  [[ $alive == 1 ]] || { echo "campaign.sh: every worker exited with jobs left (see $out/worker-*.log)" >&2; break; }
  sleep "$poll"
done

curl -sS --fail-with-body "$url/api/campaigns/$id/report" >"$out/report.json"
python3 scripts/campaign_archive.py table "$url" "$id" "$out/results.json"
python3 scripts/campaign_archive.py dump "$url" "$id" "$out/archive.json.gz"
python3 - "$out/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
f = r["fidelity"]
print("\nfidelity: N = %s, Omega/2pi = %s, %s + %s cycles, %s seeds, preset %s; %d results, %.2f CPU h" % (
    f["n"], f["frequency"], f["transient_cycles"], f["measured_cycles"], f["seeds"], f["preset"],
    r["cost"]["results"], r["cost"]["cpu_s"] / 3600))
for c in r["claims"]:
    print("claim %d: %-15s %s" % (c["id"], c["verdict"], c["reason"]))
PY
