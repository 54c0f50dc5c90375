#!/usr/bin/env python3
"""The demo's runs through both FMUs (fmpy loop, scripts/cosim.py): the paper's Section V as
published for the three controllers, the product defaults, and an emergency stop of the lead.
Writes OUT/<run>.csv and .json, the figures (scripts/plot.py) and OUT/summary.md.

    python3 scripts/results.py --out out            # what ./scripts/demo runs
    python3 scripts/results.py --out out --update   # also refresh README.md and docs/figures
"""

import argparse
import json
import os
import re
import shutil
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cosim  # noqa: E402
import plot  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FIGURES = ["fig2_v_z_u_delta.png", "fig3_h_V.png", "fig4_estimation_error.png",
           "fig5_emergency_stop.png"]
EMERGENCY = {"v0": 30.0, "v_l0": 30.0, "z0": 90.0, "v_d": 35.0, "lead_profile": 1,
             "brake_t0": 5.0, "brake_decel": 9.0, "v_l_min": 0.0}

# name: (label, scenario, mode, T, stop, overrides)
RUNS = {
    "paper-scc": ("SCC", "paper", "scc", 0.01, 20.0, cosim.PAPER),
    "paper-dobscc": ("DOBSCC, continuous (13)", "paper", "dobscc", 0.01, 20.0, cosim.PAPER),
    "paper-dobscc-sampled": ("DOBSCC, sampled-data (21)", "paper", "dobscc-sampled", 0.01, 20.0,
                             cosim.PAPER),
    "default": ("DOBSCC, sampled-data (21)", "defaults", "dobscc-sampled", 0.01, 20.0, {}),
    "emergency": ("DOBSCC, sampled-data (21)", "lead stops at 9 m/s2 from 30 m/s", "dobscc-sampled",
                  0.01, 25.0, EMERGENCY),
}


def run_all(out, fmu_dir=cosim.FMU_DIR, progress=True):
    os.makedirs(out, exist_ok=True)
    summaries = {}
    for name, (label, scenario, mode, T, stop, overrides) in RUNS.items():
        if progress:
            print(f"results: {name} ({label}, {scenario})", file=sys.stderr, flush=True)
        rows, s = cosim.run(mode, T, stop, overrides, fmu_dir=fmu_dir)
        cosim.write_csv(rows, os.path.join(out, name + ".csv"))
        with open(os.path.join(out, name + ".json"), "w") as f:
            json.dump(s, f, indent=2)
        summaries[name] = s
    plot.figures(out, out)
    table = summary_table(summaries)
    with open(os.path.join(out, "summary.md"), "w") as f:
        f.write(table)
    return summaries, table


def command(name):
    """The scripts/cosim.py command line that reproduces the run `name` alone."""
    _, _, mode, T, stop, overrides = RUNS[name]
    args = []
    rest = dict(overrides)
    if all(rest.get(k) == v for k, v in cosim.PAPER.items()):
        args.append("--paper")
        rest = {k: v for k, v in rest.items() if k not in cosim.PAPER}
    if mode != "dobscc-sampled":
        args += ["--mode", mode]
    if T != 0.01:
        args += ["--T", f"{T:g}"]
    args += [f"--set {k}={v:g}" for k, v in rest.items()]
    if stop != 20.0:
        args += ["--stop", f"{stop:g}"]
    return " ".join([".venv/bin/python scripts/cosim.py", *args])


def row_cells(s):
    """The numbers of one results row, formatted as the table shows them."""
    return [f"{s['T_s']}", f"{s['min_h']:+.4f}", f"{s['t_min_h']:.2f}", f"{s['final_v']:.3f}",
            f"{s['final_z']:.2f}", f"[{s['u_min']:.0f}, {s['u_max']:.0f}]",
            f"{s['qp_infeasible_steps']}", "yes" if s["certified"] else "no"]


def summary_table(summaries):
    lines = ["| scenario | controller | T (s) | min h between samples (m) | at t (s) | final v (m/s) "
             "| final z (m) | u range (N) | fallback samples | certified from the first sample "
             "| command |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, s in summaries.items():
        label, scenario = RUNS[name][0], RUNS[name][1]
        lines.append(f"| {scenario} | {label} | " + " | ".join(row_cells(s))
                     + f" | `{command(name)}` |")
    return "\n".join(lines) + "\n"


def replace_block(text, name, body):
    begin, end = f"<!-- BEGIN {name} -->\n", f"<!-- END {name} -->"
    pattern = re.compile(re.escape(begin) + ".*?" + re.escape(end), re.S)
    if not pattern.search(text):
        raise SystemExit(f"README.md lacks the {name} markers")
    return pattern.sub(lambda _: begin + body + end, text)


def update_readme(out):
    path = os.path.join(ROOT, "README.md")
    with open(path) as f:
        text = f.read()
    with open(os.path.join(out, "summary.md")) as f:
        text = replace_block(text, "RESULTS", f.read())
    with open(path, "w") as f:
        f.write(text)
    os.makedirs(os.path.join(ROOT, "docs", "figures"), exist_ok=True)
    for fig in FIGURES:
        for f in (fig, fig.replace(".png", ".svg")):
            shutil.copyfile(os.path.join(out, f), os.path.join(ROOT, "docs", "figures", f))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "out"))
    ap.add_argument("--fmu-dir", default=cosim.FMU_DIR)
    ap.add_argument("--update", action="store_true",
                    help="also write the table into README.md and the figures into docs/figures")
    a = ap.parse_args(argv)
    _, table = run_all(a.out, a.fmu_dir)
    print(table, end="")
    if a.update:
        update_readme(a.out)
        print("results: README.md and docs/figures updated", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
