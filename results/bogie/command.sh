#!/usr/bin/env bash
# The commands that made this folder (from the repository root, release build), issue 19:
# the paper's study on the bogie (two wheelsets in a free frame, `--model bogie`).
set -euo pipefail
cd "$(dirname "$0")"
B=../../target/release/bogieopt
# Table 4 on the bogie: the paper's settings (paper geometry), then the profile geometry.
{ time $B optimize --scenario all --model bogie --out table4_paper > table4_paper.stdout 2> table4_paper.stderr ; } 2> table4_paper.time
{ time $B optimize --scenario all --model bogie --geometry profile --out table4_profile > table4_profile.stdout 2> table4_profile.stderr ; } 2> table4_profile.time
# Figure 2's map on the bogie (P1, Cy = 0, 1e3, 1e4, 1e5; 20..60 m/s; three irregularity levels).
mkdir -p figure2
{ time $B map --model bogie --output figure2/figure2_bogie.csv --plots figure2 > figure2/stdout.txt ; } 2> figure2/time.txt
