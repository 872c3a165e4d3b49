#!/usr/bin/env bash
# dilatancy-run's --dump-format and --dump-every (issue 16): bad values refused with exit code 2
# and a message naming the flag and what it allows, nothing written; good ones write the files
# each format promises (dump.hpp, engine/cli/dump_files.hpp), and nothing is left on failure.
# Usage: test_dump_cli.sh BIN_DIR SOURCE_DIR CASE
set -uo pipefail
bin="$1/dilatancy-run"
src="$2"
case_name="$3"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

fail() { echo "FAIL: $*"; exit 1; }

# expect_refused PATTERN ARGS...: exit code 2, stderr matches PATTERN (grep -E), nothing written.
expect_refused() {
  local pattern="$1"; shift
  "$bin" --quiet --output "$tmp/out.json" "$@" >"$tmp/stdout" 2>"$tmp/stderr"
  local rc=$?
  [ "$rc" = 2 ] || fail "$* exited $rc, expected 2; stderr: $(cat "$tmp/stderr")"
  grep -qE -- "$pattern" "$tmp/stderr" || fail "$*: message does not match '$pattern': $(cat "$tmp/stderr")"
  [ -z "$(ls "$tmp" | grep -vE '^(stdout|stderr)$')" ] || fail "$*: wrote $(ls "$tmp") despite the error"
  echo "refused as expected: $* -> $(head -c 200 "$tmp/stderr")"
}

scene="$src/examples/scenes/two_disks.json"
case "$case_name" in
  dump_flags)
    allowed="--dump-format: must be json, lammps or vtu, got"
    expect_refused "$allowed 'xyz'" --scene "$scene" --dump "$tmp/d" --dump-format xyz
    expect_refused "$allowed 'LAMMPS'" --scene "$scene" --dump "$tmp/d" --dump-format LAMMPS
    expect_refused "$allowed ''" --scene "$scene" --dump "$tmp/d" --dump-format=
    expect_refused "$allowed '--quiet'" --scene "$scene" --dump "$tmp/d" --dump-format --quiet
    expect_refused "--dump-format: must be json, lammps or vtu, got 'vtk'" --scene "$scene" --dump "$tmp/d" --dump_format vtk
    expect_refused "--dump-format: needs a value" --scene "$scene" --dump "$tmp/d" --dump-format
    expect_refused "--dump-format: given more than once" --scene "$scene" --dump "$tmp/d" --dump-format json --dump-format vtu
    every="--dump-every: must be a whole number of steps in \[1, 1e12\], got"
    while read -r value; do
      expect_refused "$every '$value'" --scene "$scene" --dump "$tmp/d" --dump-every "$value"
    done <<'TABLE'
0
-5
2.5
nan
inf
1e13
10x
0x10
TABLE
    expect_refused "$every ''" --scene "$scene" --dump "$tmp/d" --dump-every ""
    expect_refused "--dump-every: needs a value" --scene "$scene" --dump "$tmp/d" --dump-every
    expect_refused "--dump-format needs --dump FILE" --scene "$scene" --dump-format lammps
    expect_refused "--dump-every needs --dump FILE" --scene "$scene" --dump-every 10
    expect_refused "--dump: cannot write '$tmp/no/such/dir/d.tmp'" --scene "$scene" --dump "$tmp/no/such/dir/d" --dump-format vtu
    echo '{"jobs": []}' >"$tmp/batch.json"
    "$bin" --quiet --batch "$tmp/batch.json" --out "$tmp/res.json" --dump-every 5 2>"$tmp/stderr"
    [ $? = 2 ] && grep -q "takes only --out and --quiet" "$tmp/stderr" || fail "--batch with --dump-every: $(cat "$tmp/stderr")"
    grep -q -- "--dump-format json|lammps|vtu" <("$bin" --help) || fail "--help does not list --dump-format"
    grep -q -- "--dump-every K" <("$bin" --help) || fail "--help does not list --dump-every"
    ;;
  dump_files)
    # The files of each format, final frame and trajectory (two_disks: 2000 steps, no walls).
    "$bin" --quiet --scene "$scene" --output "$tmp/r.json" --dump "$tmp/final.json" || fail "json exit $?"
    "$bin" --quiet --scene "$scene" --output "$tmp/r.json" --dump "$tmp/final.lammps" --dump-format lammps || fail "lammps exit $?"
    "$bin" --quiet --scene "$scene" --output "$tmp/r.json" --dump "$tmp/final.vtu" --dump-format vtu || fail "vtu exit $?"
    "$bin" --quiet --scene "$scene" --output "$tmp/r.json" --dump "$tmp/traj.jsonl" --dump-every 700 || fail "jsonl exit $?"
    "$bin" --quiet --scene "$scene" --output "$tmp/r.json" --dump "$tmp/traj.lammps" --dump-format lammps --dump-every 700 || fail "lammps traj exit $?"
    "$bin" --quiet --scene "$scene" --output "$tmp/r.json" --dump "$tmp/traj.pvd" --dump-format vtu --dump-every 700 || fail "vtu traj exit $?"
    for f in final.json final.lammps final.lammps.local final.vtu final.contacts.vtu traj.jsonl traj.lammps \
             traj.lammps.local traj.pvd traj_000000000.vtu traj_000000000.contacts.vtu traj_000000700.vtu \
             traj_000001400.vtu traj_000002000.vtu traj_000002000.contacts.vtu; do
      [ -s "$tmp/$f" ] || fail "$f missing or empty: $(ls "$tmp")"
    done
    ls "$tmp" | grep -q '\.tmp$' && fail "left .tmp files: $(ls "$tmp")"
    # Frames at 0, 700, 1400 and the final 2000: four everywhere.
    [ "$(wc -l <"$tmp/traj.jsonl")" = 4 ] || fail "traj.jsonl has $(wc -l <"$tmp/traj.jsonl") lines, expected 4"
    [ "$(grep -c '^ITEM: TIMESTEP$' "$tmp/traj.lammps")" = 4 ] || fail "traj.lammps: not 4 frames"
    [ "$(grep -c '^ITEM: NUMBER OF ENTRIES$' "$tmp/traj.lammps.local")" = 4 ] || fail "traj.lammps.local: not 4 frames"
    [ "$(grep -c '<DataSet ' "$tmp/traj.pvd")" = 8 ] || fail "traj.pvd: not 4 frames of 2 parts"
    # The final frame of a trajectory is the single-frame dump.
    tail -n 1 "$tmp/traj.jsonl" | cmp -s - "$tmp/final.json" || fail "the trajectory's last frame differs from --dump's"
    python3 - "$tmp" <<'PY' || fail "dump contents"
import json, sys
d = sys.argv[1]
final = json.load(open(d + "/final.json"))
assert final["step"] == 2000 and final["box"]["periodic_y"] is True, final["box"]
assert final["particles"]["id"] == [1, 2], final["particles"]["id"]
for key in ("x", "y", "vx", "vy", "omega", "diameter", "fx", "fy", "torque"):
    assert len(final["particles"][key]) == 2, key
steps = [json.loads(l)["step"] for l in open(d + "/traj.jsonl")]
assert steps == [0, 700, 1400, 2000], steps
atoms = open(d + "/final.lammps").read().split("\n")
assert atoms[8] == "ITEM: BOX BOUNDS pp pp pp", atoms[8]
assert atoms[12] == "ITEM: ATOMS id type x y vx vy radius omegaz fx fy tqz", atoms[12]
print("dump contents as promised")
PY
    # A failed run leaves no dump, and a file already there is kept as it was.
    echo keep >"$tmp/old.lammps"
    echo '{"box": {"lx": 20, "ly": 20}, "particles": [{"x": 1, "y": 1, "diameter": 1, "vx": 2}], "dt": 0.05, "steps": 100}' >"$tmp/fast.json"
    "$bin" --quiet --scene "$tmp/fast.json" --output "$tmp/u.json" --dump "$tmp/old.lammps" --dump-format lammps \
      --dump-every 1 2>"$tmp/stderr"
    [ $? = 3 ] || fail "the unstable run did not exit 3: $(cat "$tmp/stderr")"
    [ "$(cat "$tmp/old.lammps")" = keep ] || fail "an unstable run replaced the old dump"
    [ ! -e "$tmp/old.lammps.local" ] && [ ! -e "$tmp/u.json" ] || fail "an unstable run left files"
    "$bin" --quiet --scene "$tmp/fast.json" --output "$tmp/u.json" --dump "$tmp/bad.pvd" --dump-format vtu --dump-every 1 2>/dev/null
    ls "$tmp" | grep -qE '^bad' && fail "an unstable vtu trajectory left $(ls "$tmp" | grep -E '^bad')"
    echo "dump files as promised, none left by a failed run"
    ;;
  *) fail "unknown case $case_name" ;;
esac
