#!/usr/bin/env bash
# The frame's yaw damper (docs/research/bogie_parameters.md §3: none in one open model of
# the Manchester vehicle 1, 25 kN s/m longitudinal at ±1 m ≈ 5e4 N m s/rad in another):
# how much the unsettled value moves the bogie's linear critical speed. Writes
# critical_speeds.csv here. Run from the repository root after `cargo build --release`.
set -euo pipefail
bin=target/release/bogieopt
out=results/bogie/yaw_damper
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "primary,design,dampers_n_s_m,geometry,yaw_damping_n_m_s_rad,critical_speed_m_s,frequency_hz" > "$tmp/table.csv"
for primary in hybrid manchester; do
  for yd in 0 25000 50000 100000; do
    cfg="$tmp/$primary-$yd.toml"
    if [ "$primary" = manchester ]; then
      cat results/bogie/manchester_primary/manchester_primary.toml > "$cfg"
    else
      printf '[vehicle]\nmodel = "bogie"\n' > "$cfg"
    fi
    printf '\n[bogie]\nyaw_damping = %s\n' "$yd" >> "$cfg"
    # d0 and the paper-geometry bogie optimum of P1 (results/bogie/table4_paper).
    for design in "d0 1e5,1e3,1e5" "P1_dstar 5e5,5e5,8.09e4"; do
      set -- $design
      for g in conicity profile; do
        line=$($bin stability --model bogie --geometry "$g" --config "$cfg" --damping "$2" \
          --speeds lin:5:150:146 | grep "linear critical speed")
        v=$(echo "$line" | sed -E 's/.*speed ([0-9.]+) m\/s.*/\1/')
        f=$(echo "$line" | sed -E 's/.* at ([0-9.]+) Hz.*/\1/')
        echo "$primary,$1,\"$2\",$g,$yd,$v,$f" >> "$tmp/table.csv"
      done
    done
  done
done
mv "$tmp/table.csv" "$out/critical_speeds.csv"
