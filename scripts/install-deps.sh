#!/usr/bin/env bash
# Installs what building, running and testing need, from Debian 12's packages and (for the web
# page) the npm registry. Runs as root. `install-deps.sh test` adds Debian's chromium for the
# browser tests, clang (libFuzzer) for the fuzz run, and Debian's Slurm (slurm-wlm: slurmctld,
# slurmd, slurm-client) for the pilot tests, which start their own one-node cluster
# (tests/slurm/slurm_cluster.sh); the packages' own services are not used.
#
# Every package either command uses is named here (issue 20): installs are
# --no-install-recommends, so nothing may come from a Recommends or from what a machine happens
# to have. scripts/check-deps.sh checks the result; scripts/fresh-check.sh runs both commands on
# a minimal Debian 12 root (debootstrap --variant=minbase).
set -euo pipefail
cd "$(dirname "$0")/.."
export DEBIAN_FRONTEND=noninteractive
apt-get update
# git: the commit baked into the binaries (CMakeLists.txt; "unknown" without it), and npm's
# Recommends. ca-certificates: npm ci over https. libcli11-dev: CLI11, which reads every
# program's command line (command_line/).
packages=(ca-certificates g++ make cmake pkg-config git python3 curl
  libeigen3-dev nlohmann-json3-dev libcli11-dev libgtest-dev libbenchmark-dev libsqlite3-dev libcpp-httplib-dev)
# Debian's nodejs is v18 with npm 9; a machine with a newer Node.js (and its npm) keeps it.
command -v npm >/dev/null 2>&1 || packages+=(nodejs npm)
# The test set. libclang-rt-14-dev: clang's ASan/UBSan/libFuzzer runtimes (libclang_rt.*.a),
# only a Recommends of clang 14, Debian 12's clang. fonts-dejavu-core: the page's text in the
# screenshots (chromium only recommends fonts). mawk: awk for tests/cli. python3-pip,
# python3-setuptools, python3-wheel: tests/python's `pip install ./clients/python` into a venv.
[[ "${1:-}" == test ]] && packages+=(chromium fonts-dejavu-core clang libclang-rt-14-dev
  slurmctld slurmd slurm-client mawk python3-pip python3-setuptools python3-wheel)
# lammps (`lmp`): tests/dump reads the LAMMPS dumps back with read_dump; python3-vtk9: VTK's
# Python reader for the VTU files (for Debian's /usr/bin/python3). About 320 MB together.
[[ "${1:-}" == test ]] && packages+=(lammps python3-vtk9)
# tests/api: schema/openapi.yaml (PyYAML) held to the server's routes and answers (jsonschema).
[[ "${1:-}" == test ]] && packages+=(python3-yaml python3-jsonschema)
# docs.build: the documentation site under --strict (mkdocs.yml, docs/).
[[ "${1:-}" == test ]] && packages+=(mkdocs)
apt-get install -y --no-install-recommends "${packages[@]}"
# The page's plotly.js and the browser tests' playwright-core, exactly as locked.
npm ci --no-audit --no-fund --loglevel=error
