#!/usr/bin/env bash
# Preflight (issue 20): scripts/check-deps.sh [run|test] checks that every tool, library and
# runtime file the build and the main job (run, the default) or the whole test suite (test) will
# use is present, before anything is built. scripts/install-deps.sh installs them; demo.sh and
# test.sh call this right after it. Each missing thing is one line on stderr naming the Debian
# package that provides it (or the cause, when no package does); the exit status is then 1.
# All checks pass: one line on stdout, exit 0. Needs only bash, coreutils and grep.
#
#   CHROMIUM=PATH   the browser the page test drives (default /usr/bin/chromium, as
#                   tests/web/test_page.mjs)
set -uo pipefail
cd "$(dirname "$0")/.." || exit 2
set_name="${1:-run}"
case "$set_name" in
  run | test) ;;
  *) echo "usage: scripts/check-deps.sh [run|test]" >&2; exit 2 ;;
esac

checked=0
missing=0
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

ok() { checked=$((checked + 1)); }
# miss WHAT PACKAGE: WHAT is missing, the Debian package PACKAGE provides it.
miss() {
  checked=$((checked + 1)); missing=$((missing + 1))
  echo "check-deps: missing $1 (Debian package: $2)" >&2
}
# problem WHAT CAUSE: WHAT is not usable, for a reason no package fixes.
problem() {
  checked=$((checked + 1)); missing=$((missing + 1))
  echo "check-deps: $1: $2" >&2
}
have() { command -v "$1" >/dev/null 2>&1; }
# version_ge A B: A >= B for dotted versions (sort -V, coreutils).
version_ge() { [[ "$(printf '%s\n%s\n' "$2" "$1" | sort -V | head -n1)" == "$2" ]]; }
# any_file GLOB...: some file matches one of the globs.
any_file() { local g; for g in "$@"; do compgen -G "$g" >/dev/null && return 0; done; return 1; }

# program NAME PACKAGE [MIN_VERSION VERSION_COMMAND...]
program() {
  local name="$1" pkg="$2"
  if ! have "$name"; then
    if [[ -x "/usr/sbin/$name" || -x "/sbin/$name" ]]; then
      problem "$name" "installed in /usr/sbin but not on PATH (PATH=$PATH)"
    else
      miss "$name" "$pkg"
    fi
    return 1
  fi
  if [[ $# -ge 4 ]]; then
    local min="$3" v
    shift 3
    v="$("$@" 2>/dev/null | grep -oE '[0-9]+(\.[0-9]+)+' | head -n1)"
    if [[ -z "$v" ]] || ! version_ge "$v" "$min"; then
      miss "$name >= $min (found '${v:-no version}')" "$pkg"
      return 1
    fi
  fi
  ok
}

# header HEADER PACKAGE [CXXFLAGS...]: the C++ compiler finds #include <HEADER>.
header_found() {
  local h="$1"; shift
  if have g++; then
    printf '#include <%s>\n' "$h" | g++ -std=c++20 "$@" -E -x c++ - -o /dev/null 2>/dev/null
  else
    local d; for d in /usr/include /usr/include/eigen3; do [[ -f "$d/$h" ]] && return 0; done; return 1
  fi
}

# library NAME PACKAGE HEADER PC_MODULE MIN_VERSION CMAKE_CONFIG_GLOB [CXXFLAGS...]: a C/C++
# library as the build uses it: its header, its pkg-config version, its CMake package file.
library() {
  local name="$1" pkg="$2" h="$3" pc="$4" min="$5" cfg="$6"; shift 6
  local why=()
  header_found "$h" "$@" || why+=("no <$h>")
  if [[ -n "$pc" ]] && have pkg-config; then
    if ! pkg-config --exists "$pc"; then why+=("no pkg-config module $pc")
    elif [[ -n "$min" ]] && ! pkg-config --atleast-version="$min" "$pc"; then
      why+=("$pc $(pkg-config --modversion "$pc") < $min")
    fi
  fi
  [[ -z "$cfg" ]] || any_file $cfg || why+=("no CMake package file $cfg")
  if [[ ${#why[@]} -gt 0 ]]; then
    local text="${why[0]}" w
    for w in "${why[@]:1}"; do text+="; $w"; done
    miss "$name${min:+ >= $min} ($text)" "$pkg"
    return 1
  fi
  ok
}

# node_package NAME: node_modules/NAME is there, at the version package-lock.json locks.
node_package() {
  local name="$1" dir="node_modules/$1"
  if [[ ! -f "$dir/package.json" ]]; then
    problem "$dir" "not installed (run \`npm ci\` in $PWD; scripts/install-deps.sh does)"
    return 1
  fi
  if have node; then
    local v
    v="$(node -e 'const fs = require("fs"), n = process.argv[1];
      const want = JSON.parse(fs.readFileSync("package-lock.json")).packages["node_modules/" + n];
      const have = JSON.parse(fs.readFileSync("node_modules/" + n + "/package.json")).version;
      if (!want || want.version !== have) { console.log(have + " (package-lock.json: " + (want ? want.version : "none") + ")"); process.exit(1); }' \
      "$name" 2>&1)" || { problem "$dir" "version $v; run \`npm ci\`"; return 1; }
  fi
  ok
}

# ---- the build and the main job (run) ----------------------------------------------------
program cmake cmake 3.25 cmake --version
program ctest cmake
program make make
if program g++ g++ 12 g++ -dumpfullversion; then
  # C++20 and the linker, as the build uses them.
  printf '#include <span>\n#include <thread>\nint main() { std::thread t([] {}); t.join(); }\n' >"$work/cxx.cpp"
  g++ -std=c++20 -pthread "$work/cxx.cpp" -o "$work/cxx" 2>"$work/cxx.log" ||
    problem "g++" "cannot build a C++20 program: $(head -n1 "$work/cxx.log")"
fi
program pkg-config pkg-config
program python3 python3
program curl curl
program git git  # the commit baked into the binaries (CMakeLists.txt); npm ci's git dependencies
[[ -s /etc/ssl/certs/ca-certificates.crt ]] && ok ||
  miss "CA certificates /etc/ssl/certs/ca-certificates.crt (npm ci over https)" ca-certificates

library "Eigen" libeigen3-dev Eigen/Core eigen3 3.4 \
  "/usr/share/eigen3/cmake/Eigen3Config.cmake /usr/lib/cmake/eigen3/Eigen3Config.cmake" -I/usr/include/eigen3
library "nlohmann/json" nlohmann-json3-dev nlohmann/json.hpp nlohmann_json 3.11 \
  "/usr/share/cmake/nlohmann_json/nlohmann_jsonConfig.cmake /usr/lib/cmake/nlohmann_json/nlohmann_jsonConfig.cmake"
library "CLI11" libcli11-dev CLI/CLI.hpp CLI11 2.1 \
  "/usr/share/cmake/CLI11/CLI11Config.cmake /usr/lib/cmake/CLI11/CLI11Config.cmake /usr/lib/*/cmake/CLI11/CLI11Config.cmake"
library "cpp-httplib" libcpp-httplib-dev httplib.h cpp-httplib 0.11 ""
library "SQLite" libsqlite3-dev sqlite3.h sqlite3 3.40 ""
any_file "/usr/lib/*/libsqlite3.so" "/usr/lib/libsqlite3.so" && ok || miss "libsqlite3.so (to link)" libsqlite3-dev
library "GoogleTest" libgtest-dev gtest/gtest.h gtest 1.12 "/usr/lib/*/cmake/GTest/GTestConfig.cmake /usr/lib/cmake/GTest/GTestConfig.cmake"
library "Google Benchmark" libbenchmark-dev benchmark/benchmark.h benchmark "" \
  "/usr/lib/*/cmake/benchmark/benchmarkConfig.cmake /usr/lib/cmake/benchmark/benchmarkConfig.cmake"

program node nodejs 18 node --version
program npm npm
node_package plotly.js-dist-min  # the page's plots, served by dilatancy-server

# ---- the test suite (test) ---------------------------------------------------------------
if [[ "$set_name" == test ]]; then
  program awk mawk  # tests/cli
  # tests/python: `pip install --no-build-isolation ./clients/python` needs pip, setuptools and
  # wheel in the python3 on PATH or in Debian's /usr/bin/python3 (the test takes either).
  pip_probe='import importlib.util as u, sys; sys.exit(0 if all(u.find_spec(m) for m in ("pip", "setuptools", "wheel")) else 1)'
  if { have python3 && python3 -c "$pip_probe" 2>/dev/null; } ||
     { [[ -x /usr/bin/python3 ]] && /usr/bin/python3 -c "$pip_probe" 2>/dev/null; }; then
    ok
  else
    miss "Python's pip, setuptools and wheel (tests/python: pip install ./clients/python)" \
      "python3-pip python3-setuptools python3-wheel"
  fi
  # tests/dump (dump.lammps, dump.vtk): LAMMPS's read_dump and VTK's Python reader, in the
  # python3 on PATH or Debian's /usr/bin/python3 (the test takes either).
  if ! have lmp; then
    miss "lmp (tests/dump: LAMMPS's read_dump)" lammps
  elif ! printf 'dimension 2\natom_style sphere\nregion b block 0 1 0 1 -0.5 0.5\ncreate_box 1 b\n' |
      lmp -log none -screen none -nocite >/dev/null 2>&1; then
    problem "lmp" "does not run a 2D atom_style sphere input (a LAMMPS built without its GRANULAR package?)"
  else
    ok
  fi
  vtk_probe='from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader'
  if { have python3 && python3 -c "$vtk_probe" 2>/dev/null; } ||
     { [[ -x /usr/bin/python3 ]] && /usr/bin/python3 -c "$vtk_probe" 2>/dev/null; }; then
    ok
  else
    miss "VTK's Python reader vtkmodules.vtkIOXML (tests/dump)" python3-vtk9
  fi
  program mkdocs mkdocs  # docs.build: the documentation site under --strict
  # tests/api (api.routes, api.examples, api.live): schema/openapi.yaml read with PyYAML, its
  # schemas applied with jsonschema.
  api_probe='import yaml, jsonschema; jsonschema.Draft7Validator'
  if have python3 && python3 -c "$api_probe" 2>/dev/null; then
    ok
  else
    miss "PyYAML and jsonschema for python3 (tests/api: schema/openapi.yaml against the server)" \
      "python3-yaml python3-jsonschema"
  fi
  node_package playwright-core  # drives chromium in tests/web/test_page.mjs

  chromium="${CHROMIUM:-/usr/bin/chromium}"
  if [[ ! -x "$chromium" ]]; then
    miss "the browser $chromium (tests/web/test_page.mjs)" chromium
  elif ! "$chromium" --version >"$work/chromium.log" 2>&1 || ! grep -q Chromium "$work/chromium.log"; then
    problem "$chromium" "does not run: $(grep -v 'unexpected operator' "$work/chromium.log" | head -n1)"
  else
    ok
  fi
  any_file "/usr/share/fonts/*/*/*.ttf" "/usr/share/fonts/*/*.ttf" "/usr/share/fonts/*/*/*.otf" && ok ||
    miss "a font for the page's screenshots (/usr/share/fonts)" fonts-dejavu-core

  # The fuzz run (scripts/fuzz.sh): clang++ with ASan + UBSan + libFuzzer. clang itself says
  # which runtime archives it links; each must exist (libclang-rt-NN-dev, only a Recommends of
  # clang, is what issue 20 hit).
  if program clang++ clang; then
    # shellcheck disable=SC2054  # commas inside one flag
    flags=(-fsanitize=address,undefined,fuzzer -fno-sanitize-recover=undefined)
    runtimes=()
    while IFS= read -r f; do runtimes+=("$f"); done < <(
      clang++ "${flags[@]}" -### -x c++ /dev/null -o "$work/probe" 2>&1 |
        grep -oE '/[^" ]*libclang_rt\.[^" ]*\.a' | sort -u)
    version="$(clang++ -dumpversion 2>/dev/null)"
    rt_pkg="libclang-rt-${version%%.*}-dev"
    if [[ ${#runtimes[@]} -eq 0 ]]; then
      problem "clang++ runtimes" "clang++ -### names no libclang_rt archive for ${flags[*]}"
    else
      rt_missing=0
      for f in "${runtimes[@]}"; do
        if [[ ! -f "$f" ]]; then miss "clang's runtime $f" "$rt_pkg"; rt_missing=1; fi
      done
      [[ $rt_missing -eq 0 ]] && ok
    fi
    # Then link one fuzz target and run it once, under the options fuzz.sh uses.
    printf 'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long) { return 0; }\n' >"$work/fuzz.cpp"
    if ! clang++ "${flags[@]}" "$work/fuzz.cpp" -o "$work/fuzz" >"$work/fuzz.log" 2>&1; then
      problem "clang++" "cannot link a libFuzzer program ($rt_pkg?): $(grep -m1 -E 'error|cannot' "$work/fuzz.log")"
    elif ! ASAN_OPTIONS="detect_leaks=1:abort_on_error=1" "$work/fuzz" -runs=1 >"$work/fuzz.log" 2>&1; then
      problem "a libFuzzer program" "links but does not run (ASan needs /proc mounted): $(grep -m1 -iE 'error|fatal' "$work/fuzz.log")"
    else
      ok
    fi
  fi

  # The pilots' one-node Slurm cluster (tests/slurm/slurm_cluster.sh).
  program slurmctld slurmctld
  program slurmd slurmd
  for p in sinfo sbatch squeue scontrol scancel; do program "$p" slurm-client; done
  # slurmd (22.05) refuses to start without a cgroup filesystem at /sys/fs/cgroup, even with
  # proctrack/linuxproc and task/none: cgroup2, or a tmpfs holding cgroup v1 or v2 hierarchies
  # (its autodetection, mirrored here).
  cg_type="$(stat -f -c %T /sys/fs/cgroup 2>/dev/null)"
  case "$cg_type" in
    cgroup2fs) ok ;;
    tmpfs)
      case "$(stat -f -c %T /sys/fs/cgroup/systemd 2>/dev/null)" in
        cgroupfs) ok ;;
        cgroup2fs) [[ -d /sys/fs/cgroup/unified ]] && ok ||
          problem "/sys/fs/cgroup" "no /sys/fs/cgroup/unified beside the cgroup2 systemd hierarchy; slurmd will not start" ;;
        *) problem "/sys/fs/cgroup" "a tmpfs without cgroup hierarchies (no /sys/fs/cgroup/systemd); slurmd will not start" ;;
      esac ;;
    "") problem "/sys/fs/cgroup" "no cgroup filesystem mounted (in a chroot: mount --rbind /sys ROOT/sys); slurmd refuses to start without one" ;;
    *) problem "/sys/fs/cgroup" "holds a $cg_type filesystem, not cgroup (in a chroot: mount --rbind /sys ROOT/sys); slurmd will not start" ;;
  esac
  getent hosts localhost >/dev/null 2>&1 && ok ||
    problem "localhost" "does not resolve (the Slurm node and controller are 'localhost'): add '127.0.0.1 localhost' to /etc/hosts"
fi

if [[ $missing -gt 0 ]]; then
  install="scripts/install-deps.sh"; [[ "$set_name" == test ]] && install+=" test"
  echo "check-deps: $missing of $checked checks failed for the $set_name set ($install installs the packages)" >&2
  exit 1
fi
echo "check-deps: all $checked checks passed ($set_name set)"
