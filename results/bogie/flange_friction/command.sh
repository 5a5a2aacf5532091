#!/usr/bin/env bash
# The bogie's paper-geometry study again, with flange friction (issue 19; docs/model.md
# §4.5: bogie.flange_mu = 0.15, flange.radius_offset = 16.7 mm, the defaults since this
# commit). ../command.sh made the frictionless numbers beside it. From the repository
# root, release build; the profile geometry's Table 4 on the bogie is step 3.
set -euo pipefail
cd "$(dirname "$0")"
B=../../../target/release/bogieopt
dstar() { python3 -c "import json,sys; s=json.load(open('$1/summary.json')); r=[x for x in s['scenarios'] if x['scenario']=='$2'][0]; print(','.join('%.4g'%v for v in r['d_star']))"; }
vstar() { python3 -c "import json,sys; s=json.load(open('$1/summary.json')); r=[x for x in s['scenarios'] if x['scenario']=='$2'][0]; print(r['v_max'])"; }
step() { [ -z "${ONLY:-}" ] || [ "$ONLY" = "$1" ]; }
# 1. Table 4 on the bogie, the paper's settings (paper geometry).
if step 1; then /usr/bin/time -f "wall %e s" $B optimize --scenario all --model bogie --out table4_paper > table4_paper.stdout 2> table4_paper.stderr; fi
# 2. Per-body numbers of d0 and d* in every scenario (seed 1, 500 m).
if step 2; then
for P in P1 P2 P3 P4 P5; do
  for d in 1e5,1e3,1e5 $(dstar table4_paper $P); do
    $B simulate --model bogie --scenario $P --damping $d --json
  done
done > simulate_d0_dstar.json
fi
# 3. Table 4 on the bogie with the S1002/UIC60 profiles (flange contact from the profiles;
#    the speed search's stability check now judges flange-to-flange motion).
if step 3; then /usr/bin/time -f "wall %e s" $B optimize --scenario all --model bogie --geometry profile --out table4_profile > table4_profile.stdout 2> table4_profile.stderr; fi
# 4. Monte Carlo of P1 and P5 at d0 and d*, 1000 realisations each, paired (--compare).
if step 4; then
for P in P1 P5; do
  V=$(vstar table4_paper $P); D=$(dstar table4_paper $P)
  $B montecarlo --model bogie --scenario $P --speed $V --damping 1e5,1e3,1e5 --compare $D --realisations 1000 --seed 1 --json \
    --output montecarlo_${P}_d0_1000.csv > montecarlo_${P}_1000.summary.json
done
fi
# 5. Table 4 on the profiles again with the first version's 0.5 mm stability threshold.
if step 5; then /usr/bin/time -f "wall %e s" $B optimize --scenario all --model bogie --geometry profile --stability-threshold 5e-4 --out table4_profile_0.5mm > table4_profile_0.5mm.stdout 2> table4_profile_0.5mm.stderr; fi
# 6. Figure 2's map on the bogie with flange friction (P1, Cy = 0, 1e3, 1e4, 1e5; 20..60 m/s).
if step 6; then mkdir -p figure2; $B map --model bogie --output figure2/figure2_bogie.csv --plots figure2 > figure2/stdout.txt; fi
# 7. The profile d*'s of P1 (linear stability, and the grid test 20..64 m/s at the grid's
#    0.5 mm threshold: the amplitude of its tread limit cycle against speed).
if step 7; then
D=$(dstar table4_profile P1)
for P in P1 P2 P3 P4 P5; do
  $B stability --model bogie --geometry profile --damping $(dstar table4_profile $P) --speeds lin:5:100:96 --json > stability_profile_dstar_$P.json
done
$B critical-speed --model bogie --method grid --damping $D --v-min 20 --v-max 66 --step 4 --json --output critical_grid_profile_dstar_P1.csv > critical_grid_profile_dstar_P1.json
fi
echo done
