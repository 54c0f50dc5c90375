#!/usr/bin/env python3
"""Prints the co-simulation summaries (scripts/cosim.py --summary) as a Markdown table."""

import json
import sys

LABELS = {"scc": "SCC", "dobscc": "DOBSCC, continuous (13)", "dobscc-sampled": "DOBSCC, sampled-data (21)"}


def main(paths):
    rows = [json.load(open(p)) for p in paths]
    print("| controller | T (s) | min h between samples (m) | at t (s) | final v (m/s) | final z (m) "
          "| u range (N) | infeasible QP steps | h_e(x0, 0) (m) | Theorem 1 precondition |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for s in rows:
        print(f"| {LABELS.get(s['mode'], s['mode'])} | {s['T']} | {s['min_h']:.4f} | {s['t_min_h']:.2f} "
              f"| {s['final_v']:.3f} | {s['final_z']:.2f} | [{s['u_min']:.0f}, {s['u_max']:.0f}] "
              f"| {s['qp_infeasible_steps']} | {s['he0']:.2f} | {'holds' if s['precondition_holds'] else 'fails'} |")


if __name__ == "__main__":
    main(sys.argv[1:])
