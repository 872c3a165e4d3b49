#!/usr/bin/env bash
# Installs what building and testing need, from Debian 12's packages. Runs as root.
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
apt-get update
apt-get install -y --no-install-recommends \
  ca-certificates g++ make cmake \
  libeigen3-dev nlohmann-json3-dev libgtest-dev libbenchmark-dev python3 \
  pkg-config libsqlite3-dev libcpp-httplib-dev curl
