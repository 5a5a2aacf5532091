#!/usr/bin/env bash
# The commands that made this folder (from the repository root, release build), issue 10:
# the `profile` contact geometry (S1002 on UIC60 1:40, Manchester benchmark A-2.2).
set -euo pipefail
cd "$(dirname "$0")"
B=../../target/release/bogieopt
# Critical speed (hunting) of the paper's d0 and of the P1 optimum, from a 5 mm disturbance:
# GENSYS's ramp (the default method), 100 -> 10 m/s at 0.5, 0.25 and 0.125 m/s^2, extrapolated.
$B critical-speed --json --output critical_ramp_d0.csv --plots ramp_d0 > critical_ramp_d0.json
$B critical-speed --damping 5e5,2.411e4,4.896e4 --json --output critical_ramp_dstar.csv --plots ramp_dstar > critical_ramp_dstar.json
$B critical-speed --geometry conicity --json --output critical_ramp_conicity.csv > critical_ramp_conicity.json
$B critical-speed --geometry paper --json --output critical_ramp_paper.csv > critical_ramp_paper.json
# The grid method (constant-speed lanes, bracketed), as in the first version of this folder.
$B critical-speed --method grid --json --output critical_d0.csv --plots d0 > critical_d0.json
$B critical-speed --method grid --damping 5e5,2.411e4,4.896e4 --json --output critical_dstar.csv --plots dstar > critical_dstar.json
$B critical-speed --method grid --geometry conicity --json --output critical_conicity.csv > critical_conicity.json
$B critical-speed --method grid --geometry paper --json --output critical_paper.csv > critical_paper.json
# Table 4 with the profile geometry (the paper study's settings otherwise).
$B optimize --scenario all --geometry profile --out table4
# The same with the speed search's stability check at its default (issue 19: margin 1.1,
# flange criterion), which `table4` predates; the numbers come out the same.
$B optimize --scenario all --geometry profile --out table4_stability > table4_stability.stdout
# Figure 2's map in the profile geometry.
mkdir -p figure2
$B map --geometry profile --output figure2/figure2_profile.csv --plots figure2
# Equivalent conicity of the pair by EN 15302's method (issue 22), and the rolled / harmonic variants.
$B geometry --conicity --json --conicity-csv conicity_s1002_uic60.csv --conicity-plot conicity_s1002_uic60.png > conicity_s1002_uic60.json
$B geometry --conicity --delta-r rolled --conicity-csv conicity_s1002_uic60_rolled.csv > /dev/null
$B geometry --conicity --method harmonic --delta-r rolled --conicity-csv conicity_s1002_uic60_harmonic_rolled.csv > /dev/null
# EN 15302's reference cases E1-E9 (tests/data/en15302), at the 66 tabulated amplitudes.
D=../../tests/data/en15302
mkdir -p en15302
AMPS=$(seq -s, 0.0010 0.0001 0.0075)
while read -r n right left rr rl; do
  $B geometry --wheel-right $D/RUIC519$right.dat --wheel-left $D/RUIC519$left.dat --rail $D/SUIC519A.dat \
    --radius-right $rr --radius-left $rl --amplitudes "$AMPS" \
    --conicity-csv en15302/E$n.csv --conicity-plot en15302/E$n.png > /dev/null
done <<'CASES'
1 A A 0.46 0.46
2 B B 0.46 0.46
3 H H 0.46 0.46
4 I I 0.46 0.46
5 A A 0.46 0.459
6 B B 0.46 0.459
7 H H 0.46 0.459
8 I I 0.46 0.459
9 A B 0.46 0.46
CASES
