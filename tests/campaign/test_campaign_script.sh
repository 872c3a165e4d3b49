#!/usr/bin/env bash
# scripts/campaign.sh end to end on a tiny campaign (issue 14): a run with its own server and
# workers writes the report, the result rows and an archive; a second run on a fresh database
# brings the archive back (offline export + import) and computes nothing, with the same claims
# and the same numbers; an archive of part of the results brings back that part and runs the rest.
set -euo pipefail
src="$1"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cd "$src"
fail() { echo "FAIL: $*" >&2; exit 1; }
spec=tests/campaign/tiny.json
BIN="$2" OUT="$tmp/a" WORKERS=2 POLL_S=1 scripts/campaign.sh "$spec" >"$tmp/a.log" 2>&1 || { cat "$tmp/a.log"; fail "first run"; }
grep -q "^claim 7:" "$tmp/a.log" || { cat "$tmp/a.log"; fail "no claims printed"; }
for f in report.json results.json archive.json.gz; do [[ -s "$tmp/a/$f" ]] || fail "missing $f"; done
BIN="$2" OUT="$tmp/b" WORKERS=1 POLL_S=1 IMPORT="$tmp/a/archive.json.gz" scripts/campaign.sh "$spec" >"$tmp/b.log" 2>&1 ||
  { cat "$tmp/b.log"; fail "second run"; }
grep -q "36 results brought back" "$tmp/b.log" || { cat "$tmp/b.log"; fail "the archive was not brought back whole"; }
# Half an archive: 18 results come back, 18 are computed.
python3 - "$tmp/a/archive.json.gz" "$tmp/half.json.gz" <<'PY'
import gzip, json, sys
a = json.load(gzip.open(sys.argv[1], "rt"))
a["results"] = a["results"][::2]
json.dump(a, gzip.open(sys.argv[2], "wt"))
PY
BIN="$2" OUT="$tmp/c" WORKERS=2 POLL_S=1 IMPORT="$tmp/half.json.gz" scripts/campaign.sh "$spec" >"$tmp/c.log" 2>&1 ||
  { cat "$tmp/c.log"; fail "third run"; }
grep -q "18 results brought back from .*, 18 jobs left to run" "$tmp/c.log" || { cat "$tmp/c.log"; fail "half archive"; }
python3 - "$tmp" <<'PY'
import json, sys
t = sys.argv[1]
reports = [json.load(open("%s/%s/report.json" % (t, k))) for k in "abc"]
rows = [json.load(open("%s/%s/results.json" % (t, k))) for k in "abc"]
key = lambda r: (r["pressure"], r["mu"], r["gamma"], r["seed"])
for k in (1, 2):
    assert len(rows[k]) == 36, len(rows[k])
    a = {key(r): r["delta_phi"] for r in rows[0]}
    b = {key(r): r["delta_phi"] for r in rows[k]}
    assert a == b, "delta_phi differs after the round trip"
    assert [c["verdict"] for c in reports[0]["claims"]] == [c["verdict"] for c in reports[k]["claims"]]
    strip = lambda p: {x: p[x] for x in p if x != "job_ids"}
    assert [strip(p) for p in reports[0]["points"]] == [strip(p) for p in reports[k]["points"]]
assert reports[1]["cost"]["results"] == 36
print("round trip: same 36 results, same points and verdicts:", [c["verdict"] for c in reports[0]["claims"]])
PY
echo "campaign.sh round trip: ok"
