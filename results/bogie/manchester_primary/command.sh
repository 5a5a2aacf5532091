#!/usr/bin/env bash
# How much the bogie's results depend on its hybrid primary (issue 19): the default bogie
# (the paper's wheelsets and primary) against the Manchester benchmark's wheelsets and
# primary (manchester_primary.toml), same frame, secondary and dampers. Run from this
# folder after `cargo build --release`.
set -euo pipefail
cd "$(dirname "$0")"
B=../../../target/release/bogieopt
C=manchester_primary.toml
# 1. Linear stability of d0 on tangent track, paper and conicity geometries.
# Each point keeps its least damped mode (the full mode lists are 3 MB a file).
trim() { python3 -c "
import json,sys; d=json.load(sys.stdin)
for p in d['points']: p.pop('modes', None); p.pop('equilibrium', None)
d['note'] = 'trimmed by command.sh: each point keeps its speed, equilibrium residual and least damped mode (the full mode lists: rerun the stability command without the trim)'
json.dump(d, sys.stdout, indent=1)"; }
for g in paper conicity; do
  $B stability --model bogie --geometry $g --speeds lin:5:150:146 --json | trim > stability_hybrid_$g.json
  $B stability --config $C --geometry $g --speeds lin:5:150:146 --json | trim > stability_manchester_$g.json
done
# 2. The optimisation of P1 and P5 (population 12 x 8 generations, 100 m + 200 m, the
#    default stability check), three optimiser seeds each, for both primaries.
$B optimize --model bogie --scenario P1 --pop 12 --generations 8 --length 200 --seeds 3 --out opt_hybrid_P1 > opt_hybrid_P1.md
$B optimize --config $C --scenario P1 --pop 12 --generations 8 --length 200 --seeds 3 --out opt_manchester_P1 > opt_manchester_P1.md
$B optimize --model bogie --scenario P5 --pop 12 --generations 8 --length 200 --seeds 3 --out opt_hybrid_P5 > opt_hybrid_P5.md
$B optimize --config $C --scenario P5 --pop 12 --generations 8 --length 200 --seeds 3 --out opt_manchester_P5 > opt_manchester_P5.md
