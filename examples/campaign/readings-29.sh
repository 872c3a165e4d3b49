#!/usr/bin/env bash
# The issue-29 readings table (examples/campaign/readings-29.md) from the reports in this folder.
# Each report: scripts/campaign.sh examples/campaign/reading-NAME.json (OUT=build/reading-NAME),
# then GET /api/campaigns/1/report; "as run" is the session's archive brought back on the screening
# grid: IMPORT=examples/campaign/session.archive.json.gz WORKERS=0 scripts/campaign.sh
# examples/campaign/reading-screen-as-run.json; "as run, rerun" the same campaign computed
# afresh on another machine (the AVX-512 pair loop: other round-off, so other trajectories —
# independent samples of the same runs; reading-screen-as-run-rerun.archive.json.gz).
set -euo pipefail
cd "$(dirname "$0")/../.."
c=examples/campaign
readings=("as run=$c/reading-screen-as-run.report.json"
          "as run, rerun=$c/reading-screen-as-run-rerun.report.json"
          "phi_ini 0.835=$c/reading-phi-ini-0.835.report.json"
          "phi_ini 0.85=$c/reading-phi-ini-0.85.report.json"
          "0.82 bulk only=$c/reading-phi-ini-bulk.report.json")
for extra in plain-euler slip-capped pressure-ramp wall-damping; do
  [[ -s $c/reading-$extra.report.json ]] && readings+=("$extra=$c/reading-$extra.report.json")
done
{
  echo "# Issue 29: the readings on the screening grid (N = 500, standard preset, 3 seeds)"
  echo
  echo "Made by examples/campaign/readings-29.sh. δφ mean ± between-seed se; φ0 per curve; the claims"
  echo "that this grid (γ0,eff 1e-3 … 0.1) can decide. Compaction: significantly positive and above 1 %"
  echo "of the curve's largest |δφ| (docs/reproducing.md, \"The claims, as code\")."
  echo
  python3 scripts/readings_table.py --claims 4,5,6,8,9 --common "${readings[@]}"
  echo
  echo "## phi_ini = 0.835 at N = 500 and 2000 (the deciding points)"
  echo
  python3 scripts/readings_table.py --claims 5,8,9 --common "N 500=$c/reading-phi-ini-0.835.report.json" \
    "N 2000=$c/reading-phi-ini-0.835-n2000.report.json" | sed '/wall term/d'
  # The fidelity campaigns: N = 1000, the paper's Omega/2pi = 1e-4 and 10 + 10 cycles, 3 seeds,
  # with Fig. 4's gamma0,eff = 1 at three pressures (examples/campaign/fidelity-*.json).
  fidelity=()
  for f in "as run=fidelity-as-run-n1000" "phi_ini 0.835=fidelity-phi-ini-0.835-n1000" "phi_ini 0.85=fidelity-phi-ini-0.85-n1000"; do
    [[ -s $c/${f#*=}.report.json ]] && fidelity+=("${f%%=*}=$c/${f#*=}.report.json")
  done
  if [[ ${#fidelity[@]} -gt 0 ]]; then
    echo
    echo "## The fidelity campaigns (N = 1000, the paper's Omega/2pi = 1e-4 and 10 + 10 cycles, 3 seeds)"
    echo
    python3 scripts/readings_table.py --claims 2,4,5,6,8,9 --common "${fidelity[@]}" | sed '/wall term/d'
  fi
} > $c/readings-29.md
