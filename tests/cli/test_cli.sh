#!/usr/bin/env bash
# Drives the real dilatancy-run: example scenes run, bad input is refused with exit code 2 and
# a message naming the field, and nothing is written on failure.
# Usage: test_cli.sh BIN_DIR SOURCE_DIR CASE
set -uo pipefail
bin="$1/dilatancy-run"
src="$2"
case_name="$3"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

fail() { echo "FAIL: $*"; exit 1; }

# expect_refused FIELD ARGS...: exit code 2, stderr names FIELD, no output file written.
expect_refused() {
  local field="$1"; shift
  "$bin" --quiet --output "$tmp/out.json" "$@" >"$tmp/stdout" 2>"$tmp/stderr"
  local rc=$?
  [ "$rc" = 2 ] || fail "$* exited $rc, expected 2; stderr: $(cat "$tmp/stderr")"
  grep -q -- "$field" "$tmp/stderr" || fail "$*: message does not name $field: $(cat "$tmp/stderr")"
  [ ! -e "$tmp/out.json" ] || fail "$*: wrote an output file despite the error"
  echo "refused as expected: $* -> $(head -c 200 "$tmp/stderr")"
}

json_get() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(eval(sys.argv[2]))" "$@"; }

case "$case_name" in
  two_disks)
    "$bin" --quiet --scene "$src/examples/scenes/two_disks.json" --output "$tmp/r.json" || fail "exit $?"
    n=$(json_get "$tmp/r.json" "len(d['samples'])")
    [ "$n" -gt 0 ] || fail "no samples"
    ;;
  protocol_scene)
    "$bin" --quiet --scene "$src/examples/scenes/protocol_small.json" --output "$tmp/r.json" \
      --dump "$tmp/dump.json" || fail "exit $?"
    json_get "$tmp/r.json" "d['delta_phi'] is not None and abs(d['delta_phi']) < 0.1" | grep -q True || fail "delta_phi"
    json_get "$tmp/r.json" "len(d['phi_cycles']) == d['params']['measured_cycles']" | grep -q True || fail "phi_cycles"
    json_get "$tmp/dump.json" "len(d['contacts']) > 0 and len(d['particles']['x']) == 100" | grep -q True || fail "dump"
    ;;
  flags_run)
    "$bin" --n 100 --frequency 0.01 --transient-cycles 1 --measured_cycles 1 --growth_steps 1000 \
      --samples_per_cycle=10 >"$tmp/r.json" 2>"$tmp/progress" || fail "exit $?"
    json_get "$tmp/r.json" "d['params']['transient_cycles'] == 1 and d['params']['samples_per_cycle'] == 10" | grep -q True || fail "flags not applied"
    [ -s "$tmp/progress" ] || fail "no progress on stderr"
    ;;
  bad_flags)
    expect_refused pressure --pressure nan
    expect_refused pressure --pressure inf
    expect_refused pressure --pressure 1e5x
    expect_refused pressure --pressure -2e-3
    expect_refused n --n 5
    expect_refused n --n 2e9
    expect_refused mu --mu -1
    expect_refused normal_law --normal_law hertz
    expect_refused slip_rule --normal_law hertz_material --dt 0.02 --slip_rule 1
    expect_refused dt --normal_law hertz_material --pressure 2e-3 --dt 0.05
    expect_refused dt --dt 1
    expect_refused gamma --gamma 3
    expect_refused bogus --bogus 1
    expect_refused mu --mu 1 --mu 2
    expect_refused pressure --pressure
    # Table of malformed and extreme values: every one refused with the field named.
    while read -r field value; do
      expect_refused "$field" "--$field" "$value"
    done <<'TABLE'
pressure NaN
pressure -inf
pressure 1e400
pressure 0
pressure 0x10
pressure 2e-3,4e-3
n 0
n -4
n 4.5
n 2000000
n 1e30
dt 0
dt -0.05
dt 0.06
mu 11
gamma -1e-3
frequency 0
seed -1
seed 1e300
phi_ini 0.95
max_overlap 0
max_overlap 0.6
transient_cycles -1
measured_cycles 0
growth_steps 10
TABLE
    expect_refused gamma --gamma ""
    expect_refused n --n " 400"
    ;;
  unstable)
    # A disk that moves more than half the skin per step: the run stops with exit 3 and the
    # health check's message (what, at which step), and writes nothing.
    echo '{"box": {"lx": 20, "ly": 20}, "particles": [{"x": 1, "y": 1, "diameter": 1, "vx": 2}], "dt": 0.05, "steps": 100}' >"$tmp/fast.json"
    "$bin" --quiet --scene "$tmp/fast.json" --output "$tmp/out.json" >"$tmp/stdout" 2>"$tmp/stderr"
    rc=$?
    [ "$rc" = 3 ] || fail "fast disk exited $rc, expected 3: $(cat "$tmp/stderr")"
    grep -q "unstable: energy blow-up: kinetic energy .* of disk 0 .* at step [0-9]" "$tmp/stderr" \
      || fail "fast disk message: $(cat "$tmp/stderr")"
    [ ! -e "$tmp/out.json" ] || fail "an unstable run wrote its output"
    # A protocol run whose overlaps pass its stated bound.
    "$bin" --quiet --preset draft --n 40 --max_overlap 0.001 --output "$tmp/out.json" >"$tmp/stdout" 2>"$tmp/stderr"
    rc=$?
    [ "$rc" = 3 ] || fail "max_overlap 0.001 exited $rc, expected 3: $(cat "$tmp/stderr")"
    grep -q "unstable: overlap .* exceeds the bound 0.001000 at step [0-9]" "$tmp/stderr" \
      || fail "overlap message: $(cat "$tmp/stderr")"
    [ ! -e "$tmp/out.json" ] || fail "an unstable run wrote its output"
    echo "unstable runs stopped as expected: $(cat "$tmp/stderr")"
    ;;
  bad_scenes)
    expect_refused nonexistent --scene "$tmp/nonexistent.json"
    echo '{"box": {"lx": 20, "ly": 20}, "particles": [{"x": 1, "y": 1, "diameter": 1, "colour": 3}], "steps": 10}' >"$tmp/unknown.json"
    expect_refused "particles\[0\].colour" --scene "$tmp/unknown.json"
    echo '{"box": {"lx": 20, "ly": 20}, "particles": [{"x": 1, "y": 1, "diameter": -1}], "steps": 10}' >"$tmp/neg.json"
    expect_refused "particles\[0\].diameter" --scene "$tmp/neg.json"
    echo '{"box": {"lx": 20, "ly": 20}, "particles": [{"x": 1, "y": 1, "diameter": 1}], "steps": 10, "dt": 0.9}' >"$tmp/dt.json"
    expect_refused dt --scene "$tmp/dt.json"
    echo '{"protocol": {"n": 100, "mu": "NaN"}}' >"$tmp/str.json"
    expect_refused mu --scene "$tmp/str.json"
    head -c 40 "$src/examples/scenes/two_disks.json" >"$tmp/truncated.json"
    expect_refused "scene: not valid JSON" --scene "$tmp/truncated.json"
    python3 -c "print('[' * 100000 + ']' * 100000)" >"$tmp/deep.json"
    expect_refused "scene" --scene "$tmp/deep.json"
    : >"$tmp/empty.json"
    expect_refused "scene" --scene "$tmp/empty.json"
    # Table of malformed and extreme scenes: FIELD (a grep pattern) and the scene's JSON.
    disk='{"x": 1, "y": 1, "diameter": 1}'
    i=0
    while IFS=$'\t' read -r field json; do
      i=$((i + 1))
      printf '%s\n' "${json//DISK/$disk}" >"$tmp/t$i.json"
      expect_refused "$field" --scene "$tmp/t$i.json"
    done <<'TABLE'
scene	null
scene	[]
scene	"a scene"
particles	{"box": {"lx": 20, "ly": 20}, "particles": [], "steps": 10}
particles	{"box": {"lx": 20, "ly": 20}, "particles": {}, "steps": 10}
particles\[0\].x	{"box": {"lx": 20, "ly": 20}, "particles": [{"x": "NaN", "y": 1, "diameter": 1}], "steps": 10}
number overflow parsing .1e400	{"box": {"lx": 20, "ly": 20}, "particles": [{"x": 1e400, "y": 1, "diameter": 1}], "steps": 10}
particles\[0\].y	{"box": {"lx": 20, "ly": 20}, "particles": [{"x": 1, "y": -1e7, "diameter": 1}], "steps": 10}
particles\[0\].vx	{"box": {"lx": 20, "ly": 20}, "particles": [{"x": 1, "y": 1, "diameter": 1, "vx": "Infinity"}], "steps": 10}
particles\[0\].diameter	{"box": {"lx": 20, "ly": 20}, "particles": [{"x": 1, "y": 1, "diameter": 0}], "steps": 10}
particles\[0\].diameter	{"box": {"lx": 20, "ly": 20}, "particles": [{"x": 1, "y": 1, "diameter": true}], "steps": 10}
box.lx	{"box": {"lx": 1e7, "ly": 20}, "particles": [DISK], "steps": 10}
box.lx	{"box": {"lx": -20, "ly": 20}, "particles": [DISK], "steps": 10}
box.ly	{"box": {"lx": 20, "ly": 0}, "particles": [DISK], "steps": 10}
box	{"box": {"lx": 20, "ly": 20, "": 1}, "particles": [DISK], "steps": 10}
scene	{"": 1, "box": {"lx": 20, "ly": 20}, "particles": [DISK], "steps": 10}
steps	{"box": {"lx": 20, "ly": 20}, "particles": [DISK], "steps": -1}
steps	{"box": {"lx": 20, "ly": 20}, "particles": [DISK], "steps": 1e30}
steps	{"box": {"lx": 20, "ly": 20}, "particles": [DISK], "steps": 2.5}
dt	{"box": {"lx": 20, "ly": 20}, "particles": [DISK], "steps": 10, "dt": 0}
dt	{"box": {"lx": 20, "ly": 20}, "particles": [DISK], "steps": 10, "dt": "0.05"}
contact.mu	{"box": {"lx": 20, "ly": 20}, "particles": [DISK], "steps": 10, "contact": {"mu": -1}}
contact.normal_law	{"box": {"lx": 20, "ly": 20}, "particles": [DISK], "steps": 10, "contact": {"normal_law": "hertz"}}
contact.kt	{"box": {"lx": 20, "ly": 20}, "particles": [DISK], "steps": 10, "contact": {"normal_law": "hertz_material", "kt": 1}}
contact.youngs_modulus	{"box": {"lx": 20, "ly": 20}, "particles": [DISK], "steps": 10, "contact": {"youngs_modulus": 10}}
contact.poisson_ratio	{"box": {"lx": 20, "ly": 20}, "particles": [DISK], "steps": 10, "contact": {"normal_law": "hertz_material", "poisson_ratio": 0.6}}
dt	{"box": {"lx": 20, "ly": 20}, "particles": [DISK], "steps": 10, "dt": 0.1, "contact": {"normal_law": "hertz_material"}}
walls.diameter	{"box": {"lx": 1e6}, "particles": [DISK], "walls": {"diameter": 0.05, "y_bottom": -1, "y_top": 3}, "steps": 0}
walls.y_bottom	{"box": {"lx": 10}, "particles": [DISK], "walls": {"y_bottom": -1e300, "y_top": 1e300}, "steps": 0}
walls.y_top	{"box": {"lx": 10}, "particles": [DISK], "walls": {"y_bottom": 0, "y_top": 0.5}, "steps": 0}
protocol.n	{"protocol": {"n": 2000000}}
protocol	{"protocol": {"colour": 1}}
protocol	{"protocol": []}
TABLE
    ;;
  batch)
    # An offline batch (POST /api/offline/export's shape) runs whole; bad ones are refused.
    version=$("$bin" --version | awk '{print $2}')
    params='{"n": 64, "frequency": 0.01, "transient_cycles": 1, "measured_cycles": 2, "samples_per_cycle": 10, "growth_steps": 1000}'
    echo "{\"format\": \"dilatancy-batch\", \"version\": 1, \"export_id\": 7, \"engine_version\": \"$version\",
      \"jobs\": [{\"job_id\": 3, \"attempt\": 1, \"params\": $params}, {\"job_id\": 4, \"attempt\": 2, \"params\": $params}]}" > "$tmp/batch.json"
    "$bin" --quiet --batch "$tmp/batch.json" --out "$tmp/results.json" || fail "batch exit $?"
    json_get "$tmp/results.json" "d['format'] == 'dilatancy-results' and d['export_id'] == 7 and [r['job_id'] for r in d['results']] == [3, 4] and d['failures'] == []" | grep -q True || fail "results file: $(head -c 300 "$tmp/results.json")"
    json_get "$tmp/results.json" "d['results'][1]['attempt'] == 2 and d['results'][0]['result']['params']['n'] == 64 and d['results'][0]['provenance']['engine']['version'] == '$version'" | grep -q True || fail "result entries"
    [ ! -e "$tmp/results.json.tmp" ] || fail "left a temporary file"
    refused_batch() {  # refused_batch FIELD ARGS...: exit 2, FIELD named, no results written
      local field="$1"; shift
      rm -f "$tmp/out.json"
      "$bin" --quiet "$@" >"$tmp/stdout" 2>"$tmp/stderr"
      local rc=$?
      [ "$rc" = 2 ] || fail "$* exited $rc, expected 2; stderr: $(cat "$tmp/stderr")"
      grep -q -- "$field" "$tmp/stderr" || fail "$*: message does not name $field: $(cat "$tmp/stderr")"
      [ ! -e "$tmp/out.json" ] || fail "$*: wrote results despite the error"
      echo "refused as expected: $* -> $(head -c 200 "$tmp/stderr")"
    }
    refused_batch "--out" --batch "$tmp/batch.json"
    refused_batch "--batch" --out "$tmp/out.json"
    refused_batch "--batch" --batch "$tmp/batch.json" --out "$tmp/out.json" --mu 0.5
    sed "s/\"engine_version\": \"$version\"/\"engine_version\": \"0.0.0-other\"/" "$tmp/batch.json" > "$tmp/other.json"
    refused_batch "engine_version" --batch "$tmp/other.json" --out "$tmp/out.json"
    sed 's/"n": 64, "frequency"/"n": 63, "frequency"/' "$tmp/batch.json" > "$tmp/bad_n.json"
    refused_batch "jobs\[0\].params.n" --batch "$tmp/bad_n.json" --out "$tmp/out.json"
    refused_batch "--batch" --batch "$tmp/nonexistent.json" --out "$tmp/out.json"
    # The strict reader: a key the export does not write, and an attempt written as a decimal.
    sed 's/"attempt": 1,/"attempt": 1, "atempt": 2,/' "$tmp/batch.json" > "$tmp/typo.json"
    refused_batch "jobs\[0\].atempt" --batch "$tmp/typo.json" --out "$tmp/out.json"
    sed 's/"attempt": 2,/"attempt": 2.0,/' "$tmp/batch.json" > "$tmp/decimal.json"
    refused_batch "jobs\[1\].attempt" --batch "$tmp/decimal.json" --out "$tmp/out.json"
    ;;
  presets)
    "$bin" --list-presets >"$tmp/presets.json" 2>"$tmp/stderr" || fail "--list-presets exit $?: $(cat "$tmp/stderr")"
    json_get "$tmp/presets.json" "[p['name'] for p in d['presets']][:3] == ['draft', 'standard', 'paper']" \
      | grep -q True || fail "--list-presets names: $(cat "$tmp/presets.json")"
    json_get "$tmp/presets.json" "all(p['description'] and len(p['params']) > 10 for p in d['presets'])" \
      | grep -q True || fail "--list-presets descriptions or params"
    json_get "$tmp/presets.json" "[p for p in d['presets'] if p['name'] == 'draft'][0]['params']['frequency'] == 0.002" \
      | grep -q True || fail "--list-presets draft frequency"
    # Whole, then searched: grep -q stops reading at its match, and with pipefail the writer's
    # broken pipe would fail the test whenever text follows the match.
    help_text=$("$bin" --help) || fail "--help failed"
    grep -q "seconds per job" <<<"$help_text" || fail "--help does not describe the draft preset"
    # The preset replaces the defaults, the flags override it, wherever they stand.
    "$bin" --quiet --n 64 --transient_cycles 0 --preset draft --measured_cycles 1 --growth_steps 1000 \
      >"$tmp/r.json" 2>"$tmp/stderr" || fail "--preset draft run exit $?: $(cat "$tmp/stderr")"
    json_get "$tmp/r.json" "d['params']['frequency'] == 0.002 and d['params']['samples_per_cycle'] == 20" \
      | grep -q True || fail "preset values not applied: $(json_get "$tmp/r.json" "d['params']")"
    json_get "$tmp/r.json" "d['params']['n'] == 64 and d['params']['growth_steps'] == 1000 and d['params']['transient_cycles'] == 0" \
      | grep -q True || fail "flag overrides not applied: $(json_get "$tmp/r.json" "d['params']")"
    json_get "$tmp/r.json" "set(d['params']) == set([p for p in json.load(open('$tmp/presets.json'))['presets'] if p['name'] == 'draft'][0]['params'])" \
      | grep -q True || fail "--list-presets params keys differ from the result's params"
    expect_refused "--preset" --preset bogus
    grep -q "draft, standard, paper" "$tmp/stderr" || fail "unknown preset message lists no presets: $(cat "$tmp/stderr")"
    expect_refused "--preset" --preset
    expect_refused "--preset" --preset draft --scene "$src/examples/scenes/two_disks.json"
    expect_refused "--preset" --scene "$src/examples/scenes/two_disks.json" --preset=draft
    expect_refused "--preset" --preset draft --preset paper
    ;;
  *) fail "unknown case $case_name" ;;
esac
echo "PASS: $case_name"
