#!/usr/bin/env bash
# The check for "works on a fresh machine" (issue 20): runs the README's two Quick start commands
# on a pristine Debian 12, as a new user would, and times them. For each command it
#   1. builds a minimal Debian 12 root: debootstrap --variant=minbase bookworm, from the Debian
#      mirror this machine's apt already uses (read from /etc/apt/sources.list{,.d/*}), with
#      /etc/apt/sources.list naming bookworm, bookworm-updates and bookworm-security and an
#      /etc/hosts for localhost, as the Debian installer writes them; nothing else is installed;
#   2. clones this checkout into it (git clone of HEAD: uncommitted changes are not in it);
#   3. bind-mounts /proc, /sys (with /sys/fs/cgroup: slurmd needs it), /dev (with /dev/pts and
#      /dev/shm) into it, recursively and as slaves (unmounting them never touches this machine);
#   4. runs the command there as root via chroot with a clean environment:
#        demo: PORT=0 DEMO_EXIT=1 scripts/demo.sh  (stops by itself after its address, the
#              sweep's progress and its CSV)
#        test: scripts/test.sh                     (ctest's summary, then the fuzz run)
#      its output streamed here and into a log;
#   5. stops what is left running in the root, unmounts, removes the root (unless --keep).
# Each command gets its own fresh root (a command must work alone on a fresh machine); the
# summary gives each step's exit status and seconds, and when the demo printed its address and
# ctest its summary. Exit status 0 when every step succeeded. Needs root and network access;
# installs debootstrap, gpgv, debian-archive-keyring and git here when they are missing.
#
#   scripts/fresh-check.sh [--root DIR] [--keep] [--skip-demo] [--skip-test] [--one-root]
#                          [--timeout S] [--mirror URL] [--security-mirror URL|none]
#   --root DIR       work folder (default: a new /var/tmp/dilatancy-fresh.XXXXXX): roots in
#                    DIR/root-demo, DIR/root-test (DIR/root with --one-root), logs in DIR/logs/
#                    (kept)
#   --keep           keep the roots (unmounted) for a look: chroot DIR/root-test bash
#   --skip-demo, --skip-test   leave that command out; with both, only a root is built
#   --one-root       both commands in one root, in the README's order (demo, then test): faster,
#                    but the test command then starts from the demo's installs and build
#   --timeout S      per command (default 7200)
#   --mirror URL, --security-mirror URL|none   instead of the ones read from apt's config
set -euo pipefail
src="$(cd "$(dirname "$0")/.." && pwd)"
suite=bookworm

usage() { sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; }
base="" keep=0 do_demo=1 do_test=1 one_root=0 timeout_s=7200 mirror="" security=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --root) base="${2:?--root needs a folder}"; shift 2 ;;
    --keep) keep=1; shift ;;
    --skip-demo) do_demo=0; shift ;;
    --skip-test) do_test=0; shift ;;
    --one-root) one_root=1; shift ;;
    --timeout) timeout_s="${2:?--timeout needs seconds}"; shift 2 ;;
    --mirror) mirror="${2:?--mirror needs a URL}"; shift 2 ;;
    --security-mirror) security="${2:?--security-mirror needs a URL or none}"; shift 2 ;;
    -h | --help) usage; exit 0 ;;
    *) echo "fresh-check: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
[[ "$timeout_s" =~ ^[1-9][0-9]*$ ]] || { echo "fresh-check: --timeout needs a positive integer" >&2; exit 2; }
[[ $(id -u) -eq 0 ]] || { echo "fresh-check: run as root (debootstrap, mount, chroot)" >&2; exit 1; }

log() { echo "fresh-check: $*" >&2; }
now_us() { echo "${EPOCHREALTIME/./}"; }
since() { echo $((($(now_us) - $1) / 1000000)); }  # whole seconds since a now_us

# ---- what this machine needs -------------------------------------------------------------
host_pkgs=()
command -v debootstrap >/dev/null 2>&1 || [[ -x /usr/sbin/debootstrap ]] || host_pkgs+=(debootstrap)
command -v gpgv >/dev/null 2>&1 || host_pkgs+=(gpgv)  # debootstrap checks Release signatures
[[ -f /usr/share/keyrings/debian-archive-keyring.gpg ]] || host_pkgs+=(debian-archive-keyring)
command -v git >/dev/null 2>&1 || host_pkgs+=(git)
if [[ ${#host_pkgs[@]} -gt 0 ]]; then
  log "installing on this machine: ${host_pkgs[*]}"
  DEBIAN_FRONTEND=noninteractive apt-get update -q
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${host_pkgs[@]}"
fi
export PATH="$PATH:/usr/sbin:/sbin"

# ---- the Debian mirror apt uses here -----------------------------------------------------
# apt_sources: "URI SUITE" for each enabled deb source, one-line (*.list) and deb822 (*.sources).
apt_sources() {
  local f line
  for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list; do
    [[ -f "$f" ]] || continue
    while read -r line; do
      line="${line%%#*}"
      [[ "$line" =~ ^deb[[:space:]]+(\[[^]]*\][[:space:]]+)?([^[:space:]]+)[[:space:]]+([^[:space:]]+) ]] &&
        echo "${BASH_REMATCH[2]} ${BASH_REMATCH[3]}"
    done <"$f"
  done
  for f in /etc/apt/sources.list.d/*.sources; do
    [[ -f "$f" ]] || continue
    local types="" uris="" suites="" enabled=yes key value u s
    while IFS= read -r line || [[ -n "$line" ]]; do
      [[ "$line" =~ ^[[:space:]]*# ]] && continue  # a comment, not a paragraph's end
      if [[ -z "${line//[[:space:]]/}" ]]; then  # end of a paragraph
        if [[ " $types " == *" deb "* && "$enabled" != no ]]; then
          for u in $uris; do for s in $suites; do echo "$u $s"; done; done
        fi
        types="" uris="" suites="" enabled=yes
        continue
      fi
      [[ "$line" =~ ^([A-Za-z-]+):[[:space:]]*(.*)$ ]] || continue
      key="${BASH_REMATCH[1],,}" value="${BASH_REMATCH[2]}"
      case "$key" in
        types) types="$value" ;; uris) uris="$value" ;; suites) suites="$value" ;; enabled) enabled="${value,,}" ;;
      esac
    done < <(cat "$f"; echo)
  done
}
if [[ -z "$mirror" || -z "$security" ]]; then
  sources="$(apt_sources)"
  first_uri() { grep -E "$1" <<<"$sources" | head -n1 | cut -d' ' -f1 || true; }
  if [[ -z "$mirror" ]]; then
    mirror="$(first_uri " $suite\$")"
    [[ -n "$mirror" ]] || mirror="$(first_uri '/debian/? [a-z]+$')"
  fi
  [[ -n "$security" ]] || security="$(first_uri " $suite-security\$")"
fi
[[ -n "$mirror" ]] || { log "no Debian mirror in /etc/apt/sources.list{,.d/*}; give one with --mirror URL"; exit 1; }
if [[ -z "$security" || "$security" == none ]]; then
  log "no $suite-security source in apt's config: the roots get no security updates"
  security=""
fi
mirror="${mirror%/}" security="${security%/}"

# ---- the work folder ---------------------------------------------------------------------
if [[ -z "$base" ]]; then
  base="$(mktemp -d /var/tmp/dilatancy-fresh.XXXXXX)"
else
  mkdir -p "$base"
fi
base="$(cd "$base" && pwd -P)"
[[ "$base" =~ ^/[A-Za-z0-9._/+-]+$ && "$base" != / ]] ||
  { log "--root must be a plain path (letters, digits, . _ - + /), not '$base'"; exit 2; }
logs="$base/logs"
mkdir -p "$logs"
commit="$(git -C "$src" -c safe.directory="$src" rev-parse --short=12 HEAD)"
if [[ -n "$(git -C "$src" -c safe.directory="$src" status --porcelain --untracked-files=no)" ]]; then
  log "note: $src has uncommitted changes; the roots get a clone of HEAD ($commit) without them"
fi

# ---- roots: build, mount, clean up -------------------------------------------------------
active=()  # roots that may hold mounts or processes

mounts_under() {  # mount points at or below $1, deepest first
  local r="$1" mp rest
  while read -r _ _ _ _ mp rest; do
    [[ "$mp" == "$r" || "$mp" == "$r"/* ]] && echo "$mp"
  done </proc/self/mountinfo | sort -r
}
procs_in() {  # processes whose root directory is $1
  local r="$1" p
  for p in /proc/[0-9]*; do
    [[ "$(readlink "$p/root" 2>/dev/null)" == "$r" ]] && echo "${p#/proc/}"
  done
  return 0
}
stop_procs() {
  local r="$1" pids i
  pids="$(procs_in "$r")"
  [[ -z "$pids" ]] && return 0
  log "stopping what is left running in $r: $(tr '\n' ' ' <<<"$pids")"
  kill -TERM $pids 2>/dev/null || true
  for i in $(seq 50); do [[ -z "$(procs_in "$r")" ]] && return 0; sleep 0.1; done
  pids="$(procs_in "$r")"
  [[ -n "$pids" ]] && kill -KILL $pids 2>/dev/null || true
  sleep 0.5
}
mount_root() {
  local r="$1" d
  for d in proc sys dev; do
    mount --rbind "/$d" "$r/$d"
    mount --make-rslave "$r/$d"
  done
  mountpoint -q "$r/dev/pts" || mount --bind /dev/pts "$r/dev/pts"
}
unmount_root() {
  local r="$1" d mp
  for d in dev sys proc; do
    mountpoint -q "$r/$d" || continue
    umount -R "$r/$d" 2>/dev/null || umount -R -l "$r/$d" || true
  done
  for mp in $(mounts_under "$r"); do umount -l "$mp" 2>/dev/null || true; done
}
release_root() {  # stop, unmount, and remove unless --keep
  local r="$1"
  [[ -d "$r" ]] || return 0
  stop_procs "$r"
  unmount_root "$r"
  if [[ -n "$(mounts_under "$r")" ]]; then
    log "still mounted under $r (left in place): $(mounts_under "$r" | tr '\n' ' ')"
    return 1
  fi
  if [[ $keep -eq 1 ]]; then
    log "kept $r (unmounted)"
  else
    rm -rf --one-file-system "$r"
  fi
}
cleanup() {
  local r
  for r in "${active[@]}"; do release_root "$r" || true; done
  active=()
}
trap cleanup EXIT
trap 'exit 130' INT TERM

summary=()  # lines of the final summary
failed=0

# make_root ROOT: debootstrap, apt sources, /etc/hosts, the clone. Returns debootstrap's rc.
make_root() {
  local r="$1" name t rc
  name="$(basename "$r")"
  if [[ -e "$r" ]] && [[ -n "$(ls -A "$r")" ]]; then
    log "$r exists and is not empty: not pristine (remove it, or choose another --root)"
    return 1
  fi
  mkdir -p "$r"
  active+=("$r")
  log "debootstrap --variant=minbase $suite $r $mirror (log: $logs/debootstrap-$name.log)"
  t="$(now_us)"
  set +e
  debootstrap --variant=minbase --keyring=/usr/share/keyrings/debian-archive-keyring.gpg \
    "$suite" "$r" "$mirror" >"$logs/debootstrap-$name.log" 2>&1
  rc=$?
  set -e
  summary+=("$(printf '%-34s rc %-3s %5s s' "debootstrap ($name)" "$rc" "$(since "$t")")")
  if [[ $rc -ne 0 ]]; then
    tail -n 20 "$logs/debootstrap-$name.log" >&2
    return 1
  fi
  # As a Debian 12 machine has them: all three suites, and localhost in /etc/hosts.
  {
    echo "deb $mirror $suite main"
    echo "deb $mirror $suite-updates main"
    [[ -z "$security" ]] || echo "deb $security $suite-security main"
  } >"$r/etc/apt/sources.list" || return 1
  [[ -s "$r/etc/resolv.conf" ]] || cp -L /etc/resolv.conf "$r/etc/resolv.conf" || return 1
  local host_name
  host_name="$(cat "$r/etc/hostname" 2>/dev/null || hostname)"
  printf '127.0.0.1\tlocalhost\n127.0.1.1\t%s\n::1\t\tlocalhost ip6-localhost ip6-loopback\n' \
    "$host_name" >"$r/etc/hosts" || return 1
  # The network's settings, as a machine on this network has them: the local CA certificates
  # (a TLS-inspecting proxy's, for npm's https; ca-certificates adds them when install-deps.sh
  # installs it) and, in run_in, the proxy variables and NODE_EXTRA_CA_CERTS.
  if compgen -G "/usr/local/share/ca-certificates/*.crt" >/dev/null; then
    mkdir -p "$r/usr/local/share/ca-certificates"
    cp /usr/local/share/ca-certificates/*.crt "$r/usr/local/share/ca-certificates/" || return 1
  fi
  git -c safe.directory="$src" clone --quiet --no-hardlinks "$src" "$r/root/dilatancy" || return 1
  log "cloned $src at $(git -C "$r/root/dilatancy" rev-parse --short=12 HEAD) into $r/root/dilatancy"
}

# stamp LOG MARKS START_US PATTERN=LABEL...: copies stdin to stdout and LOG; the first line
# matching each PATTERN writes "SECONDS LABEL: LINE" to MARKS.
stamp() {
  local logf="$1" marks="$2" start="$3" line i; shift 3
  local pats=() labels=() seen=()
  for i in "$@"; do pats+=("${i%%=*}"); labels+=("${i#*=}"); seen+=(0); done
  while IFS= read -r line || [[ -n "$line" ]]; do
    printf '%s\n' "$line"
    printf '%s\n' "$line" >>"$logf"
    for i in "${!pats[@]}"; do
      if [[ ${seen[$i]} -eq 0 && "$line" =~ ${pats[$i]} ]]; then
        seen[$i]=1
        echo "$(since "$start") ${labels[$i]}: $line" >>"$marks"
      fi
    done
  done
}

# This machine's network variables, passed into the roots (nothing else of its environment is).
network_env=()
for v in http_proxy https_proxy no_proxy HTTP_PROXY HTTPS_PROXY NO_PROXY NODE_EXTRA_CA_CERTS; do
  [[ -n "${!v:-}" ]] && network_env+=("$v=${!v}")
done

# run_in ROOT NAME: the README's command NAME (demo or test) in ROOT.
run_in() {
  local r="$1" name="$2" cmd t rc logf marks
  local pats=()
  case "$name" in
    demo)
      cmd="PORT=0 DEMO_EXIT=1 scripts/demo.sh"
      pats=('^check-deps: =preflight' '^Open http=address printed' '^sweep [0-9]+: =first progress'
            '^sweep [0-9]+: (done|failed|cancelled)=sweep ended') ;;
    test)
      cmd="scripts/test.sh"
      pats=('^check-deps: =preflight' '^Test project =ctest started'
            'tests passed, [0-9]+ tests? failed out of=ctest summary' '^Total Test time=ctest time'
            '^fuzz: =fuzz result') ;;
  esac
  logf="$logs/$name.log" marks="$logs/$name.marks"
  : >"$logf"; : >"$marks"
  log "chroot $r: cd /root/dilatancy && $cmd (log: $logf)"
  t="$(now_us)"
  # In the background with a watchdog, so that Ctrl-C (the INT trap) and the time limit act at
  # once; either way everything left running in the root is stopped.
  (
    chroot "$r" /usr/bin/env -i HOME=/root USER=root LOGNAME=root SHELL=/bin/bash \
      PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin LANG=C.UTF-8 TERM=dumb \
      "${network_env[@]}" \
      /bin/bash -c "cd /root/dilatancy && $cmd" </dev/null 2>&1 |
      stamp "$logf" "$marks" "$t" "${pats[@]}"
    exit "${PIPESTATUS[0]}"
  ) &
  local job=$! watchdog i
  rm -f "$logs/$name.timed-out"
  (
    for ((i = 0; i < timeout_s; i++)); do sleep 1; kill -0 "$job" 2>/dev/null || exit 0; done
    touch "$logs/$name.timed-out"
    log "$name: still running after $timeout_s s; stopping it"
    stop_procs "$r"
  ) &
  watchdog=$!
  set +e
  wait "$job"
  rc=$?
  set -e
  kill "$watchdog" 2>/dev/null || true
  wait "$watchdog" 2>/dev/null || true
  local secs note=""
  secs="$(since "$t")"
  if [[ -f "$logs/$name.timed-out" ]]; then
    note=" (timed out after $timeout_s s)"
    [[ $rc -ne 0 ]] || rc=124
  fi
  summary+=("$(printf '%-34s rc %-3s %5s s%s   log %s' "$name: $cmd" "$rc" "$secs" "$note" "$logf")")
  local m
  while IFS= read -r m; do summary+=("    at ${m%% *} s: ${m#* }"); done <"$marks"
  [[ $rc -eq 0 ]] || failed=1
}

started="$(now_us)"
if [[ $one_root -eq 1 ]]; then
  plan=("root:$([[ $do_demo -eq 1 ]] && echo demo) $([[ $do_test -eq 1 ]] && echo test)")
else
  plan=()
  [[ $do_demo -eq 1 ]] && plan+=("root-demo:demo")
  [[ $do_test -eq 1 ]] && plan+=("root-test:test")
  [[ ${#plan[@]} -gt 0 ]] || plan=("root:")
fi
is_active() { local a; for a in "${active[@]}"; do [[ "$a" == "$1" ]] && return 0; done; return 1; }
for step in "${plan[@]}"; do
  r="$base/${step%%:*}"
  if ! make_root "$r"; then
    failed=1
    summary+=("$(basename "$r"): not built; the commands meant for it did not run")
    if is_active "$r"; then release_root "$r" || true; fi  # only a root this run created
    continue
  fi
  mount_root "$r"
  for name in ${step#*:}; do run_in "$r" "$name"; done
  release_root "$r" || failed=1
  rest=()
  for a in "${active[@]}"; do [[ "$a" == "$r" ]] || rest+=("$a"); done
  active=("${rest[@]}")
done

echo
echo "fresh-check summary: Debian $suite minbase from $mirror, commit $commit, $(nproc) cores, $(since "$started") s in all"
for line in "${summary[@]}"; do echo "  $line"; done
[[ $keep -eq 1 ]] && echo "  roots kept under $base (unmounted)"
echo "  logs in $logs"
echo "fresh-check: $([[ $failed -eq 0 ]] && echo PASSED || echo FAILED)"
exit "$failed"
