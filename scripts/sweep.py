#!/usr/bin/env python3
"""Min h between samples and the steady gap against the sampling period, through the FMUs (fmpy
loop): the paper's Section V as published for its three controllers, and the product defaults.

    .venv/bin/python scripts/sweep.py [--periods 0.001 0.01 0.05 0.1] [--stop 20]
"""

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cosim  # noqa: E402

ROWS = [
    ("SCC, paper", "scc", cosim.PAPER),
    ("DOBSCC (13), paper", "dobscc", cosim.PAPER),
    ("sampled-data DOBSCC (21), paper barrier", "dobscc-sampled", cosim.PAPER),
    ("sampled-data DOBSCC (21), defaults", "dobscc-sampled", {}),
]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--periods", type=float, nargs="+", default=[0.001, 0.01, 0.05, 0.1])
    ap.add_argument("--stop", type=float, default=20.0)
    a = ap.parse_args(argv)
    print("| controller | " + " | ".join(f"T = {T} s" for T in a.periods) + " |")
    print("|---|" + "---|" * len(a.periods))
    for label, mode, overrides in ROWS:
        cells = []
        for T in a.periods:
            _, s = cosim.run(mode, T, a.stop, overrides)
            cells.append(f"{s['min_h']:+.4f} m (gap {s['final_z']:.2f} m, "
                         f"{s['qp_infeasible_steps']} fallback)")
        print(f"| {label} | " + " | ".join(cells) + " |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
