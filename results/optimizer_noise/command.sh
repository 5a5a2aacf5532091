#!/usr/bin/env bash
# Optimiser noise (issue 21): the route and robust studies of results/route and
# results/robust rerun with 5 optimiser seeds each, and each seed's d* judged on fresh
# track. Run from the repository root after `cargo build --release`. The budget and the
# folder come from the environment: POP (12), GENS (8), O (results/optimizer_noise);
# paper_budget/command.sh runs it at the paper's 20 x 30.
set -euo pipefail
B=target/release/bogieopt
O=${O:-results/optimizer_noise}
BUDGET="--pop ${POP:-12} --generations ${GENS:-8} --length 200 --seeds 5"
# 1. The route of results/route/README.md, optimiser seeds 1..5.
$B optimize --route P1:3,P3:1,P5:1 $BUDGET --out $O/route > $O/route.md
# 2. The robust study of results/robust/README.md: one realisation and K = 8, seeds 1..5.
$B optimize --scenario P1 $BUDGET --out $O/single > $O/single.md
$B optimize --scenario P1 $BUDGET --robust 8 --out $O/robust8 > $O/robust8.md
# 3. Each seed's single and robust d* on the same 400 fresh realisations (seed 1000) as
#    results/robust, paired against seed 1's single d*.
dstar() { python3 -c "import json; d=json.load(open('$1/summary.json'))['d_star']; print(','.join(repr(x) for x in d))"; }
ref=$(dstar $O/single/seed-1)
for kind in single robust8; do
  for s in 1 2 3 4 5; do
    $B montecarlo --scenario P1 --damping "$(dstar $O/$kind/seed-$s)" --speed 60 --realisations 400 --seed 1000 \
      --length 200 --compare "$ref" --json > $O/mc_${kind}_seed$s.json
  done
done
