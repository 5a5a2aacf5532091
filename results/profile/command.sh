#!/usr/bin/env bash
# The commands that made this folder (from the repository root, release build), issue 10:
# the `profile` contact geometry (S1002 on UIC60 1:40, Manchester benchmark A-2.2).
set -euo pipefail
cd "$(dirname "$0")"
B=../../target/release/bogieopt
# Critical speed (hunting) of the paper's d0 and of the P1 optimum, from a 5 mm disturbance.
$B critical-speed --json --output critical_d0.csv --plots d0 > critical_d0.json
$B critical-speed --damping 5e5,2.411e4,4.896e4 --json --output critical_dstar.csv --plots dstar > critical_dstar.json
# The same search in the other geometries.
$B critical-speed --geometry conicity --json --output critical_conicity.csv > critical_conicity.json
$B critical-speed --geometry paper --json --output critical_paper.csv > critical_paper.json
# Figure 2's map in the profile geometry.
mkdir -p figure2
$B map --geometry profile --output figure2/figure2_profile.csv --plots figure2
