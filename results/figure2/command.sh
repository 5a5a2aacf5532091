#!/usr/bin/env bash
# The commands that made this folder (from the repository root, release build).
set -euo pipefail
cd "$(dirname "$0")"
B=../../target/release/bogieopt
# Paper Figure 2: P1, Cx = Cz = 1e5 N s/m, Cy = d1..d4 = 0, 1e3, 1e4, 1e5 N s/m,
# V = 20..60 m/s, ideal/low/high vertical irregularity, no lateral irregularity (all defaults).
$B map --output figure2.csv --plots .
# The same map with the conicity contact geometry (r_i = r0 + σλ(y − y_r), λ = 0.15).
mkdir -p conicity
$B map --geometry conicity --output figure2_conicity.csv --plots conicity
