#!/usr/bin/env bash
# The optimiser-noise study of ../command.sh at the paper's budget (population 20 x 30
# generations) instead of 12 x 8: does the robust gain or the switching gain rise above the
# seed-to-seed spread when the optimiser converges further? Run from the repository root.
set -euo pipefail
POP=20 GENS=30 O=results/optimizer_noise/paper_budget bash results/optimizer_noise/command.sh
