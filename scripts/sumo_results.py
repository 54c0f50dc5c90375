#!/usr/bin/env python3
"""The bundled SUMO scenarios at SUMO steps of 0.01, 0.1 and 1 s, the dobscc vehicles against
SUMO's own ACC, CACC, Krauss and IDM in their place: writes docs/sumo-results.md, the platoon's
time-space diagram docs/figures/sumo_platoon_time_space.png, and the table between the SUMO
markers of README.md. Run through scripts/sumo-loop's venv:

    .venv-sumo/bin/python scripts/sumo_results.py        (after one scripts/sumo-loop call)
"""

import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
SCENARIOS = ["platoon", "highway", "ring"]
STEPS = ["0.01", "0.1", "1.0"]
MODELS = ["acc", "cacc", "krauss", "idm"]


def run(scenario, step, out):
    cfg = os.path.join(ROOT, "scenarios", scenario, scenario + ".sumocfg")
    subprocess.run([sys.executable, os.path.join(HERE, "sumo_loop.py"), "--sumocfg", cfg,
                    "--step-length", step, "--compare", ",".join(MODELS), "--out", out],
                   check=True, stdout=subprocess.DEVNULL)
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def cell(c):
    gap = "-" if c["min_gap"] is None else f"{c['min_gap']:.2f}"
    return f"{c['collisions']} ({gap})"


def main():
    rows, full = [], []
    with tempfile.TemporaryDirectory() as work:
        for scenario in SCENARIOS:
            for step in STEPS:
                out = os.path.join(work, f"{scenario}-{step}")
                s = run(scenario, step, out)
                if scenario == "platoon" and step == "0.1":
                    shutil.copy(os.path.join(out, "time_space.png"),
                                os.path.join(ROOT, "docs", "figures", "sumo_platoon_time_space.png"))
                ours = s["vehicles"]
                certified = sum(v["certified"] for v in ours)
                min_h = min(v["min_h"] for v in ours if v["min_h"] is not None)
                compare = {c["model"]: c for c in s["compare"]}
                rows.append(f"| {scenario} | {step} | {cell(compare['dobscc'])} | "
                            f"{certified}/{len(ours)} | {min_h:+.3f} | "
                            + " | ".join(cell(compare[m]) for m in MODELS) + " |")
                for name, c in compare.items():
                    full.append(f"| {scenario} | {step} | {name} | {c['collisions']} | {c['min_gap']} | "
                                f"{c['min_ttc']} | {c['max_jerk']} | {c['string_stability']} |")
    head = ("| scenario | SUMO step (s) | dobscc: collisions (min gap, m) | certified | min h (m) | "
            + " | ".join(f"SUMO {'Krauss' if m == 'krauss' else m.upper()}" for m in MODELS)
            + " |\n|" + "---|" * (5 + len(MODELS)))
    table = head + "\n" + "\n".join(rows)
    doc = ["# The SUMO scenarios, measured", "",
           "`.venv-sumo/bin/python scripts/sumo_results.py` (ballistic update; each cell of the SUMO",
           "models: SUMO's collision count, then the smallest bumper gap in m):", "", table, "",
           "Every model on every run (min TTC in s, max jerk in m/s^3 from the speeds at the SUMO",
           "steps, string stability: the largest follower/leader ratio of the L2 norms of",
           "acceleration along the longest platoon):", "",
           "| scenario | step (s) | model | collisions | min gap (m) | min TTC (s) | max jerk | string stability |",
           "|---|---|---|---|---|---|---|---|", *full, ""]
    with open(os.path.join(ROOT, "docs", "sumo-results.md"), "w") as f:
        f.write("\n".join(doc))
    readme = os.path.join(ROOT, "README.md")
    text = open(readme).read()
    new = re.sub(r"(<!-- BEGIN SUMO -->\n)(?:.*?\n)?(<!-- END SUMO -->)",
                 lambda m: m.group(1) + table + "\n" + m.group(2), text, flags=re.S)
    if "<!-- BEGIN SUMO -->" not in text:
        print("sumo_results: README.md has no SUMO markers", file=sys.stderr)
        return 1
    open(readme, "w").write(new)
    print(table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
