#!/usr/bin/env bash
# Every program reads its command line by the same rules (command_line/command_line.hpp),
# driven as a user would: --help is generated and exits 0; a flag given twice, an unknown flag
# and a bad value are refused with exit code 2 and a message naming the flag (and, for a value,
# what it accepts), before anything runs or is written; environment fallbacks fill an absent
# flag only.
# Usage: test_flags_cli.sh BIN_DIR PROGRAM   (PROGRAM: run, worker, server, slurm, bench)
set -uo pipefail
bin_dir="$1"
program="$2"
tmp=$(mktemp -d)
server_pid=
cleanup() {
  [ -n "$server_pid" ] && kill -KILL "$server_pid" 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; exit 1; }

# refused EXPECTED BIN ARGS...: exit code 2, stderr holds EXPECTED (a fixed string), nothing
# written to the scratch folder.
refused() {
  local expected="$1" exe="$2"; shift 2
  (cd "$tmp/work" && "$exe" "$@") >"$tmp/stdout" 2>"$tmp/stderr"
  local rc=$?
  [ "$rc" = 2 ] || fail "$(basename "$exe") $* exited $rc, expected 2; stderr: $(cat "$tmp/stderr")"
  grep -qF -- "$expected" "$tmp/stderr" || fail "$(basename "$exe") $*: message is not '$expected': $(cat "$tmp/stderr")"
  [ -z "$(ls -A "$tmp/work")" ] || fail "$(basename "$exe") $*: wrote $(ls -A "$tmp/work") despite the error"
  echo "refused as expected: $(basename "$exe") $* -> $(head -c 200 "$tmp/stderr")"
}

# help BIN [COMMAND] WORDS...: --help exits 0 and its text holds each of WORDS.
help() {
  local exe="$1"; shift
  local args=(--help)
  if [ "${1:-}" = "--command" ]; then args=("$2" --help); shift 2; fi
  local text
  text=$("$exe" "${args[@]}") || fail "$(basename "$exe") ${args[*]} exited $?"
  for word in "$@"; do
    grep -qF -- "$word" <<<"$text" || fail "$(basename "$exe") ${args[*]} does not mention '$word'"
  done
}

mkdir "$tmp/work"
case "$program" in
  run)
    b="$bin_dir/dilatancy-run"
    help "$b" "Usage: dilatancy-run" "--transient_cycles N=10" "integer in [0, 100000]" "--checkpoint-every SECONDS=300"
    refused "--pressure: given more than once" "$b" --pressure 1e-3 --pressure=2e-3
    refused "--transient_cycles: given more than once" "$b" --transient-cycles 1 --transient_cycles 2
    refused "--quiet: given more than once" "$b" --quiet --quiet
    refused "--quiet: takes no value" "$b" --quiet=yes
    refused "--output: needs a file name, got '--quiet'" "$b" --output --quiet
    refused "--pressure: must be a finite number in [1e-07, 0.1], got 'x'" "$b" --pressure x
    refused "--n: must be an integer in [4, 1000000], got 4.5" "$b" --n 4.5
    refused "unknown flag --colour; see --help" "$b" --colour red
    refused "unexpected argument 'extra'; see --help" "$b" --preset draft extra
    refused "--threads: must be an integer in [1, 1024], got '0'" "$b" --preset draft --threads 0
    refused "--threads: must be an integer in [1, 1024], got '1.5'" "$b" --preset draft --threads 1.5
    # --help and --version answer whatever else is on the line.
    "$b" --bogus --version >/dev/null || fail "--version with a bad flag exited $?"
    ;;
  worker)
    b="$bin_dir/dilatancy-worker"
    help "$b" "Usage: dilatancy-worker --server URL" "--poll-s X=1" "in (0, 86400]" "default \$DILATANCY_TOKEN"
    ok=(--server http://127.0.0.1:9)
    refused "--server: required; see --help" "$b" --quiet
    refused "--server: given more than once" "$b" "${ok[@]}" --server http://127.0.0.1:10
    refused "--poll-s: given more than once" "$b" "${ok[@]}" --poll-s 1 --poll-s 2
    refused "--exit-when-idle: given more than once" "$b" "${ok[@]}" --exit-when-idle --exit-when-idle
    refused "--poll-s: must be a number of seconds in (0, 86400], got '0'" "$b" "${ok[@]}" --poll-s 0
    refused "--time-budget-s: must be a number of seconds in (0, 3.16224e7], got '-1'" "$b" "${ok[@]}" --time-budget-s -1
    refused "--checkpoint-every-s: must be a number of seconds in [0, 86400], got 'inf'" "$b" "${ok[@]}" --checkpoint-every-s inf
    refused "--server: must be http://HOST:PORT (port in [1, 65535], no path), got 'http://h:0'" "$b" --server http://h:0
    refused "--token: must not be empty" "$b" "${ok[@]}" --token=
    refused "--token and --token-file: give one of them" "$b" "${ok[@]}" --token t --token-file "$tmp/t"
    refused "unknown flag --colour; see --help" "$b" "${ok[@]}" --colour red
    refused "--threads: must be an integer in [1, 1024], got '2000'" "$b" "${ok[@]}" --threads 2000
    ;;
  server)
    b="$bin_dir/dilatancy-server"
    help "$b" "--port N=8080" "in [0, 65535]" "(Env:DILATANCY_TOKEN)" "--request-timeout-s S=60"
    refused "--port: given more than once" "$b" --port 1 --port 2
    refused "--private: given more than once" "$b" --private --private
    refused "--port: must be an integer in [0, 65535], got '65536'" "$b" --port 65536
    refused "--workers: must be an integer in [0, 1024], got '2.5'" "$b" --workers 2.5
    refused "--worker-threads: must be an integer in [1, 1024], got '0'" "$b" --worker-threads 0
    refused "--lease-s: must be a number of seconds in [1, 86400], got '0.5'" "$b" --lease-s 0.5
    refused "--db: needs a file name, got ''" "$b" --db ""
    refused "unknown flag --colour; see --help" "$b" --colour red
    # DILATANCY_TOKEN stands in for an absent --token: the server then listens beyond loopback...
    DILATANCY_TOKEN=env-token "$b" --host 0.0.0.0 --port 0 --port-file "$tmp/port" --workers 0 \
      --db "$tmp/db.sqlite" --quiet >"$tmp/server.out" 2>&1 &
    server_pid=$!
    for _ in $(seq 100); do [ -s "$tmp/port" ] && break; sleep 0.1; done
    [ -s "$tmp/port" ] || fail "the server with DILATANCY_TOKEN did not start: $(cat "$tmp/server.out")"
    kill -TERM "$server_pid"; wait "$server_pid"; server_pid=
    # ... and an explicit --token "" overrides it, so the same server is refused.
    DILATANCY_TOKEN=env-token refused "refusing to listen on 0.0.0.0 without a token" "$b" --host 0.0.0.0 \
      --port 0 --workers 0 --db "$tmp/db.sqlite" --token ""
    ;;
  slurm)
    b="$bin_dir/dilatancy-slurm"
    help "$b" "dilatancy-slurm submit" "status" "cancel"
    help "$b" --command submit "--pilots K REQUIRED" "in [1, 10000]" "--cpus-per-task C=1"
    ok=(submit --server http://127.0.0.1:8080 --pilots 4 --time-limit 30 --dir "$tmp/work/pilots")
    refused "--time-limit: given more than once" "$b" "${ok[@]}" --time-limit 40
    refused "--pilots: must be an integer in [1, 10000], got '4x'" "$b" submit --server http://127.0.0.1:8080 --pilots 4x --time-limit 30
    refused "a command is required: submit, status or cancel; see --help" "$b"
    refused "unexpected argument '8'; see --help" "$b" status 7 8
    "$b" help | grep -qF "dilatancy-slurm submit" || fail "dilatancy-slurm help"
    ;;
  bench)
    for name in dilatancy-bench dilatancy-service-bench dilatancy-load-bench; do
      help "$bin_dir/$name" "Usage: $name"
      refused "unknown flag --colour; see --help" "$bin_dir/$name" --colour red
    done
    b="$bin_dir/dilatancy-bench"
    refused "--n: must be a multiple of 4, got 42" "$b" --n 42
    refused "--skin: must be a number in [0.01, 1], got '5'" "$b" --skin 5
    refused "--mu: must be a number in [0, 10], got '-1'" "$b" --mu 1 --mu -1
    refused "--quick: given more than once" "$b" --quick --quick
    refused "--pair-loop: must be fastest, avx2 or portable, got 'avx'" "$b" --pair-loop avx
    refused "--threads: must be an integer in [1, 1024], got '-2'" "$b" --threads -2
    refused "--packing: needs exactly one --mu (a packing is prepared for one friction), got 2" "$b" --packing kept.ckpt
    # --packing: prepared and written the first time, read back the second (the same disks:
    # the same pairs a disk), refused for another N, naming what differs.
    kept="$tmp/kept.ckpt"
    small=(--n 400 --steps 50 --warmup 10 --repeats 1 --mu 1 --relax-max-steps 1000)
    "$b" "${small[@]}" --packing "$kept" >"$tmp/first.json" 2>"$tmp/stderr" || fail "bench --packing (write): $(cat "$tmp/stderr")"
    [ -s "$kept" ] || fail "bench --packing wrote no $kept"
    "$b" "${small[@]}" --packing "$kept" >"$tmp/second.json" 2>"$tmp/stderr" || fail "bench --packing (read): $(cat "$tmp/stderr")"
    python3 - "$tmp/first.json" "$tmp/second.json" <<'PY' || fail "bench --packing: the packing read back is not the one written"
import json, sys
a, b = (json.load(open(f))["cases"][0] for f in sys.argv[1:])
assert a["packing_read"] is False and b["packing_read"] is True, (a["packing_read"], b["packing_read"])
assert a["pairs_per_particle"] == b["pairs_per_particle"] and a["phi"] == b["phi"], (a, b)
PY
    # --also-threads: the counts timed in turn, each repeat's ratio to the first count's in its
    # round; each count from the same start (at N = 400 both run one thread: the same path).
    "$b" --n 400 --steps 50 --warmup 10 --repeats 3 --mu 1 --relax-max-steps 1000 --packing "$kept" \
      --threads 2 --also-threads 1 >"$tmp/turns.json" 2>"$tmp/stderr" || fail "bench --also-threads: $(cat "$tmp/stderr")"
    python3 - "$tmp/turns.json" <<'PY' || fail "bench --also-threads: the ratios are not each round's"
import json, math, sys
first, second = json.load(open(sys.argv[1]))["cases"]
assert (first["threads"], second["threads"]) == (2, 1), (first["threads"], second["threads"])
assert len(first["ns_per_particle_step_all"]) == len(second["ns_per_particle_step_all"]) == 3
assert first["ratio_to_first_all"] == [1.0, 1.0, 1.0], first["ratio_to_first_all"]
for a, b, r in zip(first["ns_per_particle_step_all"], second["ns_per_particle_step_all"], second["ratio_to_first_all"]):
    assert math.isclose(r, b / a, rel_tol=1e-12), (a, b, r)
assert math.isclose(second["ratio_to_first"], sorted(second["ratio_to_first_all"])[1], rel_tol=1e-12)
assert first["pairs_per_particle"] == second["pairs_per_particle"] and first["phi"] == second["phi"], (first, second)
PY
    echo "bench --also-threads: ratios $(python3 -c "import json; c=json.load(open('$tmp/turns.json'))['cases'][1]; print(c['ratio_to_first_all'])")"
    "$b" --n 800 --steps 50 --warmup 10 --repeats 1 --mu 1 --relax-max-steps 1000 --packing "$kept" >/dev/null 2>"$tmp/stderr"
    rc=$?
    [ "$rc" = 1 ] && grep -qF -- "--packing $kept: made with other parameters: n = 400" "$tmp/stderr" || fail "bench --packing of another N: rc $rc, $(cat "$tmp/stderr")"
    echo "bench --packing: written, read back, another N refused: $(tail -c 200 "$tmp/stderr")"
    refused "--jobs: must be a multiple of 10, got 15" "$bin_dir/dilatancy-service-bench" --jobs 15
    refused "--seconds: must be a number of seconds in (0, 86400], got '0'" "$bin_dir/dilatancy-load-bench" --seconds 0
    refused "--streams: given more than once" "$bin_dir/dilatancy-load-bench" --streams 1 --streams 2
    ;;
  *) fail "unknown program $program" ;;
esac
echo "PASS: flags_$program"
