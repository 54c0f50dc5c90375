#!/usr/bin/env python3
"""Min h between samples for every controller and sampling period, through the FMUs:
the README's sampling table.   python3 scripts/sweep.py"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cosim  # noqa: E402

PERIODS = [0.001, 0.01, 0.05, 0.1]
MODES = [("scc", "SCC"), ("dobscc", "DOBSCC continuous (13)"), ("dobscc-sampled", "DOBSCC sampled-data (21)")]

print("| controller | " + " | ".join(f"T = {T} s" for T in PERIODS) + " |")
print("|---|" + "---|" * len(PERIODS))
for mode, label in MODES:
    cells = []
    for T in PERIODS:
        _, s = cosim.run(mode, T, 20.0)
        cells.append(f"{s['min_h']:+.4f} m (v {s['final_v']:.2f}, {s['qp_infeasible_steps']} fallback)")
    print(f"| {label} | " + " | ".join(cells) + " |")
