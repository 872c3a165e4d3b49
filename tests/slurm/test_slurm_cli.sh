#!/usr/bin/env bash
# dilatancy-slurm refuses a bad command line before anything runs or is written: exit 2, the
# message names the flag. Needs no Slurm (nothing valid reaches sbatch).
# Usage: test_slurm_cli.sh BIN_DIR
set -uo pipefail
bin="$1/dilatancy-slurm"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

refused() {  # refused FLAG ARGS...
  local flag="$1"; shift
  DILATANCY_TOKEN=secret-token "$bin" "$@" >"$tmp/stdout" 2>"$tmp/stderr"
  local rc=$?
  [ "$rc" = 2 ] || fail "$* exited $rc, expected 2; stderr: $(cat "$tmp/stderr")"
  grep -q -- "$flag" "$tmp/stderr" || fail "$*: message does not name $flag: $(cat "$tmp/stderr")"
  [ ! -e "$tmp/pilots" ] || fail "$*: wrote $tmp/pilots despite the error"
  echo "refused as expected: $* -> $(head -c 200 "$tmp/stderr")"
}

ok=(submit --server http://127.0.0.1:8080 --pilots 4 --time-limit 30 --dir "$tmp/pilots")
refused "--pilots" submit --server http://127.0.0.1:8080 --time-limit 30 --dir "$tmp/pilots"
refused "--pilots" "${ok[@]/#4/0}"
refused "--concurrent" "${ok[@]}" --concurrent 5
refused "--time-limit" submit --server http://127.0.0.1:8080 --pilots 4 --time-limit 1:2:3:4 --dir "$tmp/pilots"
refused "--time-limit" submit --server http://127.0.0.1:8080 --pilots 4 --time-limit 0:59 --dir "$tmp/pilots"
refused "--partition" "${ok[@]}" --partition 'a;b'
refused "--account" "${ok[@]}" --account '$(id)'
refused "--cpus-per-task" "${ok[@]}" --cpus-per-task 0
refused "--server" submit --server "ftp://x" --pilots 4 --time-limit 30 --dir "$tmp/pilots"
refused "--dir" submit --server http://127.0.0.1:8080 --pilots 4 --time-limit 30 --dir "$tmp/with space"
refused "--colour" "${ok[@]}" --colour red
refused "--pilots" "${ok[@]}" --pilots 5
refused "ARRAY_JOB_ID" status 12x
refused "ARRAY_JOB_ID" cancel
refused "unknown command" launch
help_text=$("$bin" --help) || fail "--help failed"  # whole first: grep -q would close the pipe early
grep -q "dilatancy-slurm submit" <<<"$help_text" || fail "--help"
echo "PASS: slurm_flags"
