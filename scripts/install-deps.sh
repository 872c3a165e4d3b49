#!/usr/bin/env bash
# Installs what building, running and testing need, from Debian 12's packages and (for the web
# page) the npm registry. Runs as root. `install-deps.sh test` adds Debian's chromium for the
# browser tests, clang (libFuzzer) for the fuzz run, and Debian's Slurm (slurm-wlm: slurmctld,
# slurmd, slurm-client) for the pilot tests, which start their own one-node cluster
# (tests/slurm/slurm_cluster.sh); the packages' own services are not used.
set -euo pipefail
cd "$(dirname "$0")/.."
export DEBIAN_FRONTEND=noninteractive
apt-get update
packages=(ca-certificates g++ make cmake
  libeigen3-dev nlohmann-json3-dev libgtest-dev libbenchmark-dev python3
  pkg-config libsqlite3-dev libcpp-httplib-dev curl)
# Debian's nodejs is v18 with npm 9; a machine with a newer Node.js (and its npm) keeps it.
command -v npm >/dev/null 2>&1 || packages+=(nodejs npm)
[[ "${1:-}" == test ]] && packages+=(chromium clang slurmctld slurmd slurm-client)
apt-get install -y --no-install-recommends "${packages[@]}"
# The page's plotly.js and the browser tests' playwright-core, exactly as locked.
npm ci --no-audit --no-fund --loglevel=error
