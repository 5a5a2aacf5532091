#!/usr/bin/env python3
"""The safety diagnostics of Table 4's d0 and d* at V* (profile geometry): one
`bogieopt simulate --json` per design, the optimisation's track seed 1. Writes safety.csv."""
import json, subprocess, sys
B = sys.argv[1] if len(sys.argv) > 1 else "../../../target/release/bogieopt"
s = json.load(open("summary.json"))
rows = ["scenario,design,speed_m_s,cx,cy,cz,wear_N,safety_N,instability_rms_N,instability_limit_N,max_y_over_q,nadal_limit,max_lateral_displacement_m,flange_contact_fraction,status"]
for sc in s["scenarios"]:
    for name, d in [("d0", [1e5, 1e3, 1e5]), ("d*", sc["d_star"])]:
        out = subprocess.run([B, "simulate", "--geometry", "profile", "--scenario", sc["scenario"], "--speed", str(sc["v_max"]),
                              "--damping", ",".join(repr(x) for x in d), "--json"], capture_output=True, text=True, check=True)
        o = json.loads(out.stdout)
        rows.append(",".join(str(x) for x in [sc["scenario"], name, sc["v_max"], *d, o["wear"], o["safety"], o["instability_rms"],
                                              o["instability_limit"], o["max_y_over_q"], o["nadal_limit"],
                                              o["max_lateral_displacement"], o["flange_contact_fraction"], o["status"]]))
open("safety.csv", "w").write("\n".join(rows) + "\n")
print("\n".join(rows))
