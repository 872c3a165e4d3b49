#!/usr/bin/env bash
# Quick start, part 1: install, build, and run the main job — dilatancy-server with one local
# worker per core, a small demo sweep submitted to it (8 draft jobs, a few minutes on 2 cores),
# its progress, then its results as CSV. The server keeps serving until Ctrl-C.
#
#   PORT=8080 (default)   DATA=dilatancy-data (default; the SQLite file lives there)
#   DEMO_EXIT=1           stop the server once the demo sweep is done (for scripts)
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/server-lib.sh
scripts/install-deps.sh >&2
scripts/check-deps.sh run >&2
scripts/build.sh >&2

port="${PORT:-8080}"
data="${DATA:-dilatancy-data}"
mkdir -p "$data"
rm -f "$data/port"
build/bin/dilatancy-server --db "$data/dilatancy.sqlite" --port "$port" --port-file "$data/port" &
server=$!
trap 'kill -TERM "$server" 2>/dev/null; wait "$server" 2>/dev/null || true' EXIT
trap 'exit 130' INT TERM

wait_for_server "$data/port" "$server"

sweep=$(curl -sS --fail-with-body -X POST "$url/api/sweeps" -H 'Content-Type: application/json' -d '{
  "name": "demo", "preset": "draft", "pressure": [2e-3],
  "gamma": {"log": [1e-3, 1e-1, 4]}, "mu": [0.1, 1.0], "seeds": 1}')
id=$(python3 -c 'import json,sys; print(json.load(sys.stdin)["id"])' <<<"$sweep")
echo "demo sweep submitted: $sweep"
echo
echo "Open $url/ in a browser; the API is at $url/api/ (see docs/api.md). Ctrl-C stops the server."
echo

state=""
for _ in $(seq 1 3600); do  # at most an hour
  summary=$(curl -sS "$url/api/sweeps/$id")
  line=$(python3 -c 'import json,sys
s = json.load(sys.stdin); c = s["counts"]
eta = "" if s["eta_s"] is None else " eta %.0f s" % s["eta_s"]
print(s["state"], "%5.1f%%" % (100 * s["progress"]), " ".join("%s %d" % kv for kv in c.items()) + eta)' <<<"$summary")
  echo "sweep $id: $line"
  state=${line%% *}
  [[ "$state" == done || "$state" == failed || "$state" == cancelled ]] && break
  sleep 5
done
echo
curl -sS "$url/api/results.csv?sweep=$id"
echo
[[ "${DEMO_EXIT:-0}" == 1 ]] && exit 0
echo "Serving $url/ until Ctrl-C."
wait "$server"
