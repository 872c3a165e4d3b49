# Sourced by scripts that start dilatancy-server on a --port-file (demo.sh, study.sh).
# wait_for_server PORT_FILE PID [LOG]: waits at most 10 s for the port file, fails when the
# server exits first; sets url=http://127.0.0.1:PORT.
wait_for_server() {
  local port_file="$1" pid="$2" log="${3:-}" hint=""
  [[ -n "$log" ]] && hint=" (see $log)"
  for _ in $(seq 1 100); do
    [[ -s "$port_file" ]] && break
    kill -0 "$pid" 2>/dev/null || { echo "dilatancy-server did not start$hint" >&2; exit 1; }
    sleep 0.1
  done
  [[ -s "$port_file" ]] || { echo "dilatancy-server did not start within 10 s$hint" >&2; exit 1; }
  url="http://127.0.0.1:$(cat "$port_file")"
}
