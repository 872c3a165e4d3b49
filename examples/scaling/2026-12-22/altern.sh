#!/usr/bin/env bash
# old/new alternating at a given N from a kept packing
n=$1; pack=$2; steps=$3; out=$4; shift 4
: > $out
for round in ${ROUNDS:-1 2}; do
  for bin in /tmp/old-build/bin/dilatancy-bench /work/main/build/bin/dilatancy-bench; do
    $bin --n $n --steps $steps --warmup ${WARMUP:-100} --repeats 3 --mu 1 --threads 2 --also-threads 1 --gamma 0.01 --relax-max-steps 20000 --packing $pack "$@" 2>/dev/null |
      python3 -c "
import json,sys; d=json.load(sys.stdin)
for c in d['cases']: print('$bin', $n, 'T%d'%c['threads'], round(c['ns_per_particle_step'],2), [round(x,2) for x in c['ns_per_particle_step_all']], c['packing_read'], 'rebuilds', c['neighbor_rebuilds'], 'pairs', round(c['pairs_per_particle'],3), 'contacts', round(c['contacts_per_particle'],3), 'rss_mb', round(c['peak_rss_mb']), flush=True)
" >> $out
  done
done
