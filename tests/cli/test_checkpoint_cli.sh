#!/usr/bin/env bash
# dilatancy-run's checkpoints (issue 16), driven as a user would: bad values of --checkpoint,
# --checkpoint-every and --resume are refused (exit 2, the flag and the reason named, nothing
# written); a run killed (SIGKILL) after a checkpoint, or stopped by SIGTERM, and resumed prints
# the uninterrupted run's JSON, byte for byte but for wall_time_s.
# Usage: test_checkpoint_cli.sh BIN_DIR SOURCE_DIR CASE
set -uo pipefail
bin="$1/dilatancy-run"
src="$2"
case_name="$3"
tmp=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null; done
  rm -rf "$tmp"
}
trap cleanup EXIT

fail() { echo "FAIL: $*"; exit 1; }

# A protocol run of a few seconds here, walls and shear on.
run_args=(--n 400 --mu 0.5 --gamma 0.05 --frequency 0.001 --transient-cycles 2 --measured-cycles 2
          --growth-steps 2000 --samples-per-cycle 20 --relax-max-steps 40000)

# expect_refused PATTERN ARGS...: exit code 2, stderr matches PATTERN, no output file written.
expect_refused() {
  local pattern="$1"; shift
  rm -f "$tmp/out.json"
  "$bin" --quiet --output "$tmp/out.json" "$@" >"$tmp/stdout" 2>"$tmp/stderr"
  local rc=$?
  [ "$rc" = 2 ] || fail "$* exited $rc, expected 2; stderr: $(cat "$tmp/stderr")"
  grep -q -- "$pattern" "$tmp/stderr" || fail "$*: message does not match '$pattern': $(cat "$tmp/stderr")"
  [ ! -e "$tmp/out.json" ] || fail "$*: wrote an output file despite the error"
  echo "refused as expected: $* -> $(head -c 300 "$tmp/stderr")"
}

# The result without its wall-time fields, for a byte-for-byte comparison.
strip_wall_time() { sed -E 's/"wall_time_s":[^,}]*,?//g' "$1"; }

same_result() {  # same_result A B WHAT
  strip_wall_time "$1" >"$tmp/a.stripped"
  strip_wall_time "$2" >"$tmp/b.stripped"
  cmp -s "$tmp/a.stripped" "$tmp/b.stripped" || fail "$3: the result differs from the uninterrupted run's"
  [ "$(wc -c <"$tmp/a.stripped")" -gt 2000 ] || fail "$3: suspiciously short result"
  echo "$3: identical to the uninterrupted run ($(wc -c <"$1") bytes, wall_time_s aside)"
}

# Waits until FILE has a line matching PATTERN (a bounded poll: at most 240 s, generous for a
# loaded machine; the verdict does not depend on how long it takes).
wait_for_line() {
  local end=$((SECONDS + 240))
  while ((SECONDS < end)); do grep -q -- "$1" "$2" 2>/dev/null && return 0; sleep 0.05; done
  fail "no line '$1' in $2 after 240 s: $(tail -3 "$2")"
}

# A valid checkpoint of a tiny run: written at its first safe point after 1 ms, and rewritten
# through the run (the last one near its end); one at 90 % whatever the run's speed (a hold there,
# released at once since /dev/null exists, writes one first).
small_args=(--n 64 --frequency 0.01 --transient-cycles 1 --measured-cycles 1 --growth-steps 1000 --samples-per-cycle 10)
make_small_checkpoint() {
  DILATANCY_TEST_HOLD_AT=0.9 DILATANCY_TEST_HOLD_RELEASE=/dev/null \
    "$bin" --quiet "${small_args[@]}" --checkpoint "$1" --checkpoint-every 0.001 >/dev/null 2>"$tmp/stderr" \
    || fail "small run with --checkpoint exited $?: $(cat "$tmp/stderr")"
  [ -s "$1" ] || fail "no checkpoint written to $1"
  [ ! -e "$1.tmp" ] || fail "left $1.tmp behind"
}

case "$case_name" in
  checkpoint_flags)
    while read -r value; do
      expect_refused "--checkpoint-every: must be a number of seconds in (0, 1e9]" \
        "${small_args[@]}" --checkpoint "$tmp/ck" --checkpoint-every "$value"
    done <<'TABLE'
0
-1
nan
inf
1e10
5s
0x10
TABLE
    expect_refused "--checkpoint-every: must be a number of seconds" "${small_args[@]}" --checkpoint "$tmp/ck" --checkpoint-every ""
    expect_refused "--checkpoint-every needs --checkpoint FILE" "${small_args[@]}" --checkpoint-every 5
    expect_refused "--checkpoint: needs a value" "${small_args[@]}" --checkpoint
    expect_refused "--checkpoint: needs a file name" "${small_args[@]}" --checkpoint --quiet
    expect_refused "--checkpoint: given more than once" "${small_args[@]}" --checkpoint "$tmp/a" --checkpoint "$tmp/b"
    expect_refused "--checkpoint: cannot write '$tmp/no/such/dir/ck.tmp'" "${small_args[@]}" --checkpoint "$tmp/no/such/dir/ck"
    expect_refused "--checkpoint and --output must name different files" "${small_args[@]}" --checkpoint "$tmp/out.json"
    expect_refused "--resume and --dump must name different files" "${small_args[@]}" --resume "$tmp/d" --dump "$tmp/d"
    expect_refused "--checkpoint and --resume are for protocol runs" --scene "$src/examples/scenes/two_disks.json" --checkpoint "$tmp/ck"
    echo '{"format": "dilatancy-batch"}' >"$tmp/batch.json"
    "$bin" --quiet --batch "$tmp/batch.json" --out "$tmp/r.json" --resume "$tmp/ck" >/dev/null 2>"$tmp/stderr"
    [ $? = 2 ] && grep -q "takes only --out and --quiet" "$tmp/stderr" || fail "--batch with --resume: $(cat "$tmp/stderr")"

    # --resume: every reason to refuse a checkpoint, named.
    expect_refused "--resume: '$tmp/none' refused: cannot open" "${small_args[@]}" --resume "$tmp/none"
    make_small_checkpoint "$tmp/good.ck"
    cp "$src/examples/scenes/two_disks.json" "$tmp/not.ck"
    expect_refused "--resume: .* refused: not a dilatancy checkpoint" "${small_args[@]}" --resume "$tmp/not.ck"
    head -c 3000 "$tmp/good.ck" >"$tmp/truncated.ck"
    expect_refused "--resume: .* refused: truncated: the header announces" "${small_args[@]}" --resume "$tmp/truncated.ck"
    head -c 20 "$tmp/good.ck" >"$tmp/short.ck"
    expect_refused "--resume: .* refused: truncated: 20 bytes" "${small_args[@]}" --resume "$tmp/short.ck"
    python3 - "$tmp/good.ck" "$tmp/flipped.ck" <<'EOF'
import sys
b = bytearray(open(sys.argv[1], 'rb').read())
b[len(b) // 2] ^= 0x01
open(sys.argv[2], 'wb').write(b)
EOF
    expect_refused "--resume: .* refused: checksum mismatch" "${small_args[@]}" --resume "$tmp/flipped.ck"
    expect_refused "--resume: .* refused: made with other parameters: mu = 1 in the checkpoint, 0.5 in this run" \
      "${small_args[@]}" --mu 0.5 --resume "$tmp/good.ck"
    expect_refused "--resume: .* refused: made with other parameters: n = 64 in the checkpoint, 4000 in this run" \
      --resume "$tmp/good.ck"
    # Another engine version: the version string rewritten and the checksum made right again.
    python3 - "$tmp/good.ck" "$tmp/other_version.ck" <<'EOF'
import struct, sys
b = bytearray(open(sys.argv[1], 'rb').read())
n = struct.unpack_from('<I', b, 32)[0]
b[36:36 + n] = b'9' * n  # same length, another version
h = 0xcbf29ce484222325
for c in bytes(b[:24]) + bytes(b[32:]):
    h = ((h ^ c) * 0x100000001b3) & 0xffffffffffffffff
struct.pack_into('<Q', b, 24, h)
open(sys.argv[2], 'wb').write(b)
EOF
    expect_refused "--resume: .* refused: made by engine version 9*; this is engine version" \
      "${small_args[@]}" --resume "$tmp/other_version.ck"
    # The good one resumes, and the result is the uninterrupted run's.
    "$bin" --quiet "${small_args[@]}" --output "$tmp/full.json" || fail "small run exit $?"
    "$bin" --quiet "${small_args[@]}" --resume "$tmp/good.ck" --output "$tmp/resumed.json" 2>"$tmp/stderr" \
      || fail "resume exited $?: $(cat "$tmp/stderr")"
    same_result "$tmp/full.json" "$tmp/resumed.json" "resumed from the small run's last checkpoint"
    ;;
  checkpoint_resume)
    "$bin" --quiet "${run_args[@]}" --output "$tmp/full.json" || fail "uninterrupted run exit $?"

    # Killed outright after a checkpoint (a node lost): resumed from the file. The run is held
    # at half its length after writing a checkpoint there (the test hook, test_hooks.hpp), so
    # the kill comes while it runs however fast the engine is.
    DILATANCY_TEST_HOLD_AT=0.5 "$bin" --quiet "${run_args[@]}" --checkpoint "$tmp/ck" --checkpoint-every 0.2 \
      --output "$tmp/killed.json" 2>"$tmp/killed.err" &
    pid=$!; pids+=("$pid")
    wait_for_line "test hold: held at .* after a checkpoint" "$tmp/killed.err"
    [ -s "$tmp/ck" ] || fail "held after a checkpoint, but no $tmp/ck"
    kill -KILL "$pid"
    wait "$pid"
    rc=$?
    [ "$rc" = 137 ] || fail "the killed run exited $rc, expected 137: $(tail -3 "$tmp/killed.err")"
    [ ! -e "$tmp/killed.json" ] || fail "the killed run wrote its output"
    "$bin" "${run_args[@]}" --resume "$tmp/ck" --checkpoint "$tmp/ck" --output "$tmp/resumed.json" 2>"$tmp/stderr" \
      || fail "resume exited $?: $(cat "$tmp/stderr")"
    grep -q "resuming from $tmp/ck (" "$tmp/stderr" || fail "no resume note: $(cat "$tmp/stderr")"
    echo "after SIGKILL: $(grep -o 'resuming from [^)]*)' "$tmp/stderr")"
    same_result "$tmp/full.json" "$tmp/resumed.json" "killed and resumed"

    # SIGTERM (Slurm's time limit): a checkpoint at the next safe point, exit 130, the reason.
    # Sent while the run is held (as above), so it cannot have ended first.
    DILATANCY_TEST_HOLD_AT=0.5 "$bin" "${run_args[@]}" --checkpoint "$tmp/ck2" --checkpoint-every 1000 \
      --output "$tmp/term.json" 2>"$tmp/term.err" &
    pid=$!; pids+=("$pid")
    wait_for_line "test hold: held at " "$tmp/term.err"
    kill -TERM "$pid"
    wait "$pid"
    rc=$?
    [ "$rc" = 130 ] || fail "SIGTERM: exited $rc, expected 130: $(tail -3 "$tmp/term.err")"
    grep -q "interrupted; checkpoint written to $tmp/ck2 (.*): go on with --resume $tmp/ck2" "$tmp/term.err" \
      || fail "SIGTERM message: $(tail -3 "$tmp/term.err")"
    [ ! -e "$tmp/term.json" ] || fail "the stopped run wrote its output"
    echo "SIGTERM: $(tail -1 "$tmp/term.err")"
    "$bin" --quiet "${run_args[@]}" --resume "$tmp/ck2" --output "$tmp/resumed2.json" || fail "resume exit $?"
    same_result "$tmp/full.json" "$tmp/resumed2.json" "stopped by SIGTERM and resumed"
    ;;
  *) fail "unknown case $case_name" ;;
esac
echo "PASS: $case_name"
