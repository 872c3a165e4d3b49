#!/usr/bin/env bash
# The benchmark's workload in LAMMPS, for a ratio: dilatancy-bench prepares the sheared N-disk
# packing (N = 4000 by default), writes its bulk disks as a LAMMPS data file and times its own
# steps; LAMMPS (`lmp`, Debian's `lammps` package) then runs the same disks, density, dt = 0.05
# and skin 0.15 with `pair_style gran/hooke/history` (kn = 1, kt = 1/2, Coulomb μ = 1, damping
# on) or `pair_style granular` (hooke, linear_history), 2D, y periodic in place of the walls, on
# one core. Prints both ns per particle-step and the ratio. Not part of the test suite.
#
#   scripts/lammps-compare.sh [N] [STEPS]      # needs a built tree (scripts/build.sh)
#   STYLE=granular scripts/lammps-compare.sh   # LAMMPS's general granular pair style
#
# The physics is not identical (LAMMPS's damping is per unit effective mass, its walls are
# absent): the cost per particle-step of the same contact network is what is compared.
set -euo pipefail
cd "$(dirname "$0")/.."
n="${1:-4000}"
steps="${2:-6000}"
style="${STYLE:-hooke/history}"
if ! command -v lmp >/dev/null; then
  echo "lammps-compare: lmp not found; install it with: apt-get install -y lammps" >&2
  exit 2
fi
bench=build/bin/dilatancy-bench
[[ -x "$bench" ]] || { echo "lammps-compare: $bench missing; run scripts/build.sh" >&2; exit 2; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

ours="$("$bench" --n "$n" --steps "$steps" --repeats 3 --mu 1 --lammps-data "$work/packing.data" 2>/dev/null)"
ours_ns="$(printf '%s\n' "$ours" | sed -n 's/.*"ns_per_particle_step": \([0-9.e+-]*\),*$/\1/p' | head -1)"

case "$style" in
  hooke/history)
    # kn kt gamma_n gamma_t xmu dampflag: gamma per unit effective mass (LAMMPS's convention).
    pair="pair_style gran/hooke/history 1.0 0.5 1.0 1.0 1.0 1
pair_coeff * *" ;;
  granular)
    pair="pair_style granular
pair_coeff * * hooke 1.0 1.0 tangential linear_history 0.5 1.0 1.0 damping velocity" ;;
  *) echo "lammps-compare: STYLE must be hooke/history or granular" >&2; exit 2 ;;
esac

cat > "$work/in.bench" <<EOF
units lj
dimension 2
atom_style sphere
boundary p p p
comm_modify vel yes
read_data $work/packing.data
$pair
neighbor 0.15 bin
neigh_modify delay 0 every 1 check yes
fix integrate all nve/sphere disc
fix plane all enforce2d
timestep 0.05
thermo 1000
run 500
run $steps
EOF
lmp -in "$work/in.bench" -log "$work/log.lammps" -screen none
# LAMMPS's summary: "Loop time of T on 1 procs for STEPS steps with N atoms" (the last run).
loop="$(grep '^Loop time of' "$work/log.lammps" | tail -1)"
atoms="$(printf '%s\n' "$loop" | awk '{print $(NF-1)}')"
seconds="$(printf '%s\n' "$loop" | awk '{print $4}')"
lammps_ns="$(awk -v t="$seconds" -v s="$steps" -v n="$atoms" 'BEGIN { printf "%.1f", t * 1e9 / (s * n) }')"
neighs="$(grep -E '^(Ave neighs/atom|Neighbor list builds)' "$work/log.lammps" | tail -2 | tr '\n' ';')"
ours_pairs="$(printf '%s\n' "$ours" | sed -n 's/.*"pairs_per_particle": \([0-9.e+-]*\),*$/\1/p' | head -1)"
ours_builds="$(printf '%s\n' "$ours" | sed -n 's/.*"neighbor_rebuilds": \([0-9]*\),*$/\1/p' | head -1)"
echo "workload: N = $atoms disks, $steps steps, dt = 0.05, mu = 1, one core"
echo "dilatancy: pairs per particle $ours_pairs (half list), rebuilds $ours_builds per $steps steps"
echo "LAMMPS: $neighs"
echo "dilatancy: $ours_ns ns per particle-step"
echo "LAMMPS ($style): $lammps_ns ns per particle-step   ($loop)"
awk -v a="$lammps_ns" -v b="$ours_ns" 'BEGIN { printf "ratio LAMMPS / dilatancy: %.1f\n", a / b }'
