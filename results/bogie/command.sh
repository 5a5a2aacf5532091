#!/usr/bin/env bash
# The commands that made this folder (from the repository root, release build), issue 19:
# the paper's study on the bogie (two wheelsets in a free frame, `--model bogie`), with the
# speed search's stability check at its default (--stability-margin 1.1).
set -euo pipefail
cd "$(dirname "$0")"
B=../../target/release/bogieopt
dstar() { python3 -c "import json,sys; s=json.load(open('$1/summary.json')); r=[x for x in s['scenarios'] if x['scenario']=='$2'][0]; print(','.join('%.4g'%v for v in r['d_star']))"; }
vstar() { python3 -c "import json,sys; s=json.load(open('$1/summary.json')); r=[x for x in s['scenarios'] if x['scenario']=='$2'][0]; print(r['v_max'])"; }
# 1. Table 4 on the bogie, the paper's settings (paper geometry).
$B optimize --scenario all --model bogie --out table4_paper > table4_paper.stdout 2> table4_paper.stderr
# 2. Figure 2's map on the bogie (P1, Cy = 0, 1e3, 1e4, 1e5; 20..60 m/s; three irregularity levels).
mkdir -p figure2
$B map --model bogie --output figure2/figure2_bogie.csv --plots figure2 > figure2/stdout.txt
# 3. Monte Carlo of P1 and P5 at d0 and at their d* (paper geometry), 200 realisations each.
mkdir -p montecarlo
for P in P1 P5; do
  V=$(vstar table4_paper $P); D=$(dstar table4_paper $P)
  $B montecarlo --model bogie --scenario $P --speed $V --damping 1e5,1e3,1e5 --realisations 200 --seed 1 --json \
    --output montecarlo/${P}_d0.csv --plots montecarlo/${P}_d0 > montecarlo/${P}_d0.summary.json
  $B montecarlo --model bogie --scenario $P --speed $V --damping $D --realisations 200 --seed 1 --json \
    --output montecarlo/${P}_dstar.csv --plots montecarlo/${P}_dstar > montecarlo/${P}_dstar.summary.json
done
# 4. Linear critical speed of d0 and of each scenario's d* (tangent track), paper geometry.
mkdir -p stability
$B stability --model bogie --geometry paper --json --speeds lin:5:150:146 > stability/paper_d0.json
for P in P1 P2 P3 P4 P5; do
  $B stability --model bogie --geometry paper --damping $(dstar table4_paper $P) --speeds lin:5:150:146 --json > stability/paper_dstar_$P.json
done
# 5. Monte Carlo of P1 and P5 at d0 and d*, 1000 realisations each (the same realisations
#    0..999 of seed 1 for both designs, so the differences are paired).
for P in P1 P5; do
  V=$(vstar table4_paper $P); D=$(dstar table4_paper $P)
  $B montecarlo --model bogie --scenario $P --speed $V --damping 1e5,1e3,1e5 --realisations 1000 --seed 1 --json \
    --output montecarlo/${P}_d0_1000.csv > montecarlo/${P}_d0_1000.summary.json
  $B montecarlo --model bogie --scenario $P --speed $V --damping $D --realisations 1000 --seed 1 --json \
    --output montecarlo/${P}_dstar_1000.csv > montecarlo/${P}_dstar_1000.summary.json
done
# 6. The profile geometry: linear and nonlinear (GENSYS ramp from 100 m/s) critical speed of
#    d0 and of the paper-geometry P1 d* (Table 4 on the profiles is left for a later run).
D1=$(dstar table4_paper P1)
$B stability --model bogie --geometry profile --json --speeds lin:5:150:146 > stability/profile_d0.json
$B stability --model bogie --geometry profile --damping $D1 --json --speeds lin:5:150:146 > stability/profile_paper_dstar_P1.json
$B critical-speed --model bogie --json --output stability/critical_ramp_profile_d0.csv > stability/critical_ramp_profile_d0.json
$B critical-speed --model bogie --damping $D1 --json --output stability/critical_ramp_profile_paper_dstar_P1.csv > stability/critical_ramp_profile_paper_dstar_P1.json
# d0's ramps fail at once (a 5 mm shift derails it at 100 and at 60 m/s); the grid method instead.
$B critical-speed --model bogie --v-max 60 --json --output stability/critical_ramp_profile_d0_from60.csv > stability/critical_ramp_profile_d0_from60.json
$B critical-speed --model bogie --method grid --v-max 60 --json --output stability/critical_grid_profile_d0.csv > stability/critical_grid_profile_d0.json
# Per-body numbers of d0 and d* in every scenario (paper geometry).
for P in P1 P2 P3 P4 P5; do
  for d in 1e5,1e3,1e5 $(dstar table4_paper $P); do
    $B simulate --model bogie --scenario $P --damping $d --json
  done
done > simulate_d0_dstar.json
echo done
