#!/usr/bin/env bash
# final measurements, one after another
out=/work/packs/final.txt; : > $out
fmt() { python3 -c "
import json,sys; d=json.load(sys.stdin)
for c in d['cases']: print('$1', c['n'], 'T%d'%c['threads'], round(c['ns_per_particle_step'],2), [round(x,2) for x in c['ns_per_particle_step_all']], 'cpu', round(c['cpu_ns_per_particle_step'],2), 'rebuilds', c['neighbor_rebuilds'], '/', c['steps'], 'pairs', round(c['pairs_per_particle'],3), 'prep_s', round(c['preparation_s']), 'rss_mb', round(c['peak_rss_mb']), 'B/disk', round(c['peak_rss_bytes_per_disk']), flush=True)
" >> $out; }
new=/work/main/build/bin/dilatancy-bench; old=/tmp/old-build/bin/dilatancy-bench
$new --n 4000 --steps 20000 --warmup 2000 --repeats 3 --mu 1 --threads 2 --also-threads 1 2>/dev/null | fmt new
$new --n 64000 --steps 6250 --warmup 2000 --repeats 3 --mu 1 --threads 2 --also-threads 1 2>/dev/null | fmt new
$new --n 256000 --steps 1562 --warmup 20000 --repeats 3 --mu 1 --threads 2 --also-threads 1 --gamma 0.01 --relax-max-steps 20000 --packing /work/packs/n256000.ckpt 2>/dev/null | fmt new
$new --n 1000000 --steps 500 --warmup 20000 --repeats 3 --mu 1 --threads 2 --also-threads 1 --gamma 0.01 --relax-max-steps 20000 --packing /work/packs/n1e6.ckpt 2>/dev/null | fmt new
$new --n 4000 --steps 20000 --warmup 2000 --repeats 3 --mu 1 --threads 2 --also-threads 1 2>/dev/null | fmt new
$old --n 1000000 --steps 500 --warmup 20000 --repeats 3 --mu 1 --threads 2 --also-threads 1 --gamma 0.01 --relax-max-steps 20000 --packing /work/packs/n1e6.ckpt 2>/dev/null | fmt old
echo done >> $out
