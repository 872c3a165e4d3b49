#!/usr/bin/env bash
# The scaling with the thread counts timed in turn (dilatancy-bench --also-threads, this
# session's bench): the speed-up as the median of each round's ratio, ratio_to_first.
out=${OUT:-/work/packs/turns.txt}; : > $out
fmt() { python3 -c "
import json,sys; d=json.load(sys.stdin)
for c in d['cases']: print(c['n'], 'T%d'%c['threads'], round(c['ns_per_particle_step'],2), [round(x,2) for x in c['ns_per_particle_step_all']], 'ratio', round(c['ratio_to_first'],3), [round(x,3) for x in c['ratio_to_first_all']], 'rebuilds', c['neighbor_rebuilds'], '/', c['steps'], 'rss_mb', round(c['peak_rss_mb']), flush=True)
" >> $out; }
b=/work/main/build/bin/dilatancy-bench
big() { echo "--n $1 --steps $2 --warmup 20000 --mu 1 --threads 2 --also-threads 1 --gamma 0.01 --relax-max-steps 20000 --packing $3"; }
$b --n 4000 --steps 20000 --warmup 2000 --repeats 5 --mu 1 --threads 2 --also-threads 1 2>/dev/null | fmt
$b --n 64000 --steps 6250 --warmup 2000 --repeats 5 --mu 1 --threads 2 --also-threads 1 2>/dev/null | fmt
for k in ${ROUNDS:-1 2}; do
  $b $(big 256000 1562 /work/packs/n256000.ckpt) --repeats 5 2>/dev/null | fmt
  $b $(big 1000000 500 /work/packs/n1e6.ckpt) --repeats 3 2>/dev/null | fmt
done
echo done >> $out
