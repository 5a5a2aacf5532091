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
