#!/usr/bin/env bash
# The ceiling of a 2-thread speed-up on this machine: one 1-thread run alone, two 1-thread runs
# at once (each its own copy: what running both cores costs a core), the 2-thread team; cycled.
b=${BENCH:-/work/main/build/bin/dilatancy-bench}
out=${OUT:-/work/packs/ceiling/cycle.txt}  # the rounds in ceiling.txt: the first whole, the second stopped after its pair; : > $out
a="--n 256000 --steps 1562 --warmup 5000 --gamma 0.01 --relax-max-steps 20000 --packing /work/packs/n256000.ckpt --repeats 3 --mu 1"
fmt() { python3 -c "
import json,sys; d=json.load(open('$2'))
for c in d['cases']: print('$1', c['n'], 'T%d'%c['threads'], round(c['ns_per_particle_step'],2), [round(x,2) for x in c['ns_per_particle_step_all']], 'rebuilds', c['neighbor_rebuilds'], flush=True)
" >> $out; }
for k in 1 2 3; do
  $b $a --threads 1 > /tmp/cy_alone.json 2>/dev/null; fmt alone /tmp/cy_alone.json
  $b $a --threads 1 > /tmp/cy_p1.json 2>/dev/null & p=$!
  $b $a --threads 1 > /tmp/cy_p2.json 2>/dev/null; wait $p
  fmt pairA /tmp/cy_p1.json; fmt pairB /tmp/cy_p2.json
  $b $a --threads 2 > /tmp/cy_t2.json 2>/dev/null; fmt team /tmp/cy_t2.json
done
echo done >> $out
