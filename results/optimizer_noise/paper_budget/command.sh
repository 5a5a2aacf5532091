#!/usr/bin/env bash
# The optimiser-noise study of ../command.sh at the paper's budget (population 20 x 30
# generations) instead of 12 x 8: does the robust gain or the switching gain rise above the
# seed-to-seed spread when the optimiser converges further? Run from the repository root.
set -euo pipefail
B=target/release/bogieopt
O=results/optimizer_noise/paper_budget
$B optimize --route P1:3,P3:1,P5:1 --pop 20 --generations 30 --length 200 --seeds 5 --out $O/route > $O/route.md
$B optimize --scenario P1 --pop 20 --generations 30 --length 200 --seeds 5 --out $O/single > $O/single.md
$B optimize --scenario P1 --pop 20 --generations 30 --length 200 --robust 8 --seeds 5 --out $O/robust8 > $O/robust8.md
ref=$(python3 -c "import json; d=json.load(open('$O/single/seed-1/summary.json'))['d_star']; print(','.join(repr(x) for x in d))")
for kind in single robust8; do
  for s in 1 2 3 4 5; do
    d=$(python3 -c "import json; d=json.load(open('$O/$kind/seed-$s/summary.json'))['d_star']; print(','.join(repr(x) for x in d))")
    $B montecarlo --scenario P1 --damping "$d" --speed 60 --realisations 400 --seed 1000 --length 200 \
      --compare "$ref" --json > $O/mc_${kind}_seed$s.json
  done
done
