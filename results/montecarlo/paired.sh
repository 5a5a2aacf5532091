#!/usr/bin/env bash
# Paired comparisons (issue 21): d0 against d* on the same realisations, with
# `montecarlo --compare`. Run from the repository root after `cargo build --release`.
set -euo pipefail
B=target/release/bogieopt
M=results/montecarlo
$B montecarlo --scenario P1 --damping 1e5,1e3,1e5 --realisations 200 --seed 1 \
  --compare 5e5,2.411e4,4.896e4 --plots $M/paired_p1 --json > $M/paired_p1.json
$B montecarlo --scenario P5 --damping 1e5,1e3,1e5 --realisations 1000 --seed 1 --backend simd-f32 \
  --compare 499999.9399765911,499999.4655741205,43610.03792751904 --plots $M/paired_p5 --json > $M/paired_p5.json
