#!/usr/bin/env bash
# The bogie in P5 (R = 350 m, 25 m/s, paper geometry, flange friction: the defaults), seed 1,
# 500 m: the trace charts of d0 and of the P5 optimum of results/bogie/flange_friction
# (5.0e5, 1.27e4, 1.40e5 N s/m). Run from the repository root after `cargo build --release`.
# Keeps the PNGs (the SVGs are the same charts, 0.5 MB each).
set -euo pipefail
out=results/bogie/trace_P5
for d in "d0 1e5,1e3,1e5" "dstar 5.0e5,1.27e4,1.40e5"; do
  set -- $d
  target/release/bogieopt simulate --scenario P5 --model bogie --damping "$2" --plots "$out/$1" --json > "$out/$1.json"
  rm "$out/$1/trace.svg"
done
# Table 4's bogie gains (d0 against each scenario's d* of results/bogie/flange_friction) with
# the 100 m run-in and with 300 m: runin.csv.
{
  echo "scenario,run_in_m,wear_d0_N,wear_dstar_N,gain_percent"
  for sc in "P1 4.76e5,3.50e5,4.69e3" "P2 1.6,7.89e3,5.00e5" "P3 0.4,1.86e4,5.00e5" "P4 0.3,1.56e4,5.00e5" "P5 5.0e5,1.27e4,1.40e5"; do
    set -- $sc
    for ri in 100 300; do
      a=$(target/release/bogieopt simulate --scenario "$1" --model bogie --run-in $ri --json | python3 -c "import json,sys; print(json.load(sys.stdin)['wear'])")
      b=$(target/release/bogieopt simulate --scenario "$1" --model bogie --damping "$2" --run-in $ri --json | python3 -c "import json,sys; print(json.load(sys.stdin)['wear'])")
      python3 -c "a, b = $a, $b; print('$1,$ri,%.4f,%.4f,%.2f' % (a, b, 100 * (a - b) / a))"
    done
  done
} > "$out/runin.csv"
