#!/usr/bin/env bash
# Is the 100 m run-in long enough for the paper study's optima? d0 against each scenario's
# d* of results/paper_study/table4.md (the wheelset model, paper geometry, at V*, seed 1,
# 500 m window) with run-ins of 100, 300 and 1000 m: runin.csv; and the trace charts of P5
# at d0 and d* (trace_P5_d0/, trace_P5_dstar/, PNG only). Run from the repository root
# after `cargo build --release`.
set -euo pipefail
out=results/paper_study/runin
bin=target/release/bogieopt
wear() { $bin simulate --json "$@" | python3 -c "import json,sys; print(json.load(sys.stdin)['wear'])"; }
{
  echo "scenario,speed_m_s,run_in_m,wear_d0_N,wear_dstar_N,gain_percent"
  for sc in "P1 60 5.000e5,2.411e4,4.896e4" "P2 50 5.000e5,5.000e5,3.353e4" "P3 40 5.000e5,5.000e5,3.615e4" \
            "P4 30 5.000e5,5.000e5,4.129e4" "P5 25 5.000e5,5.000e5,4.361e4"; do
    set -- $sc
    for ri in 100 300 1000; do
      a=$(wear --scenario "$1" --speed "$2" --run-in $ri)
      b=$(wear --scenario "$1" --speed "$2" --damping "$3" --run-in $ri)
      python3 -c "a, b = $a, $b; print('$1,$2,$ri,%.4f,%.4f,%.2f' % (a, b, 100 * (a - b) / a))"
    done
  done
} > "$out/runin.csv"
for d in "d0 1e5,1e3,1e5" "dstar 5.000e5,5.000e5,4.361e4"; do
  set -- $d
  $bin simulate --scenario P5 --speed 25 --damping "$2" --plots "$out/trace_P5_$1" > /dev/null
  rm "$out/trace_P5_$1/trace.svg"
done
