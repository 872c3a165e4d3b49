#!/usr/bin/env bash
# Before (bfddd80) and after (the team build, the no-spill chunks), alternating, on the kept
# packings; then 10^6 with the new build. ns per particle-step, medians of 3.
out=${OUT:-/work/packs/final-b.txt}; : > $out
fmt() { python3 -c "
import json,sys; d=json.load(sys.stdin)
for c in d['cases']: print('$1', c['n'], 'T%d'%c['threads'], round(c['ns_per_particle_step'],2), [round(x,2) for x in c['ns_per_particle_step_all']], 'rebuilds', c['neighbor_rebuilds'], '/', c['steps'], flush=True)
" >> $out; }
new=/work/main/build/bin/dilatancy-bench; old=/tmp/old-build/bin/dilatancy-bench
big="--n 256000 --steps 1562 --warmup 20000 --repeats 3 --mu 1 --threads 2 --also-threads 1 --gamma 0.01 --relax-max-steps 20000 --packing /work/packs/n256000.ckpt"
$new $big 2>/dev/null | fmt new
$old $big 2>/dev/null | fmt old
$new $big 2>/dev/null | fmt new
$old $big 2>/dev/null | fmt old
$new --n 1000000 --steps 500 --warmup 20000 --repeats 3 --mu 1 --threads 2 --also-threads 1 --gamma 0.01 --relax-max-steps 20000 --packing /work/packs/n1e6.ckpt 2>/dev/null | fmt new
echo done >> $out
