#!/usr/bin/env python3
"""Runs every FMI 3.0 FMU of target/fmu3 alone in the Reference-FMUs' fmusim (co-simulation),
with plain stepping and with event mode plus early return, logging every FMI call; exits 1 when
a run fails, an FMI call returns anything but OK/Warning, an output is not finite, or (event
mode) a controller's reported nextEventTime is not the next multiple of its T_s.

    python3 scripts/fmusim_check.py [--fmusim PATH] [--fmu-dir DIR]

fmusim is not on any package registry: build it from the Reference-FMUs sources (the C fmusim,
v0.0.3x, `fmusim/`) or install a release binary, then pass --fmusim or set $FMUSIM. Without it
the script says so and exits 2.
"""

import argparse
import csv
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import zipfile
import xml.etree.ElementTree as ET

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def find_fmusim(given):
    for candidate in (given, os.environ.get("FMUSIM"), shutil.which("fmusim")):
        if candidate and os.access(candidate, os.X_OK):
            return candidate
    return None


def period(path):
    """T_s of a controller FMU (its start value), None for a plant."""
    with zipfile.ZipFile(path) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    for v in root.find("ModelVariables"):
        if v.get("name") == "T_s":
            return float(v.get("start"))
    return None


def run(fmusim, path, event_mode, work):
    out, log = os.path.join(work, "out.csv"), os.path.join(work, "calls.log")
    args = [fmusim, "--interface-type", "cs", "--output-file", out, "--log-fmi-calls",
            "--fmi-log-file", log]
    if event_mode:
        args += ["--event-mode-used", "--early-return-allowed"]
    r = subprocess.run(args + [path], capture_output=True, text=True)
    problems = []
    if r.returncode != 0:
        problems.append(f"exit {r.returncode}: {(r.stdout + r.stderr).strip()[-200:]}")
        return problems, 0
    calls = open(log).read().splitlines()
    bad = [c for c in calls if re.search(r"-> (Discard|Error|Fatal)", c)]
    problems += [f"FMI call failed: {c[:160]}" for c in bad[:3]]
    with open(out) as f:
        rows = list(csv.reader(f))
    for row in rows[1:]:
        if not all(math.isfinite(float(x)) for x in row):
            problems.append(f"non-finite output at t = {row[0]}")
            break
    t_s = period(path)
    if event_mode and t_s:
        events = [float(m) for m in re.findall(r"nextEventTime=([-0-9.e+]+)\)", "\n".join(calls))]
        for k, te in enumerate(events, start=1):
            if abs(te - k * t_s) > 1e-9 * max(1.0, te):
                problems.append(f"event {k} reported at {te}, expected {k * t_s}")
                break
        if not events:
            problems.append("no time event reported")
    return problems, len(rows) - 1


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmusim", help="the fmusim executable (default $FMUSIM, then PATH)")
    ap.add_argument("--fmu-dir", default=os.path.join(ROOT, "target", "fmu3"))
    a = ap.parse_args(argv)
    fmusim = find_fmusim(a.fmusim)
    if not fmusim:
        print("fmusim_check: no fmusim (pass --fmusim PATH or set $FMUSIM)", file=sys.stderr)
        return 2
    fmus = sorted(f for f in os.listdir(a.fmu_dir) if f.endswith(".fmu")) if os.path.isdir(a.fmu_dir) else []
    if not fmus:
        print(f"fmusim_check: no FMUs in {a.fmu_dir}: run scripts/build-fmu", file=sys.stderr)
        return 2
    failed = 0
    print("| FMU | stepping | rows | result |\n|---|---|---|---|")
    for name in fmus:
        for event_mode in (False, True):
            with tempfile.TemporaryDirectory() as work:
                problems, rows = run(fmusim, os.path.join(a.fmu_dir, name), event_mode, work)
            mode = "event mode, early return" if event_mode else "plain"
            print(f"| {name} | {mode} | {rows} | {'; '.join(problems) or 'ok'} |")
            failed += bool(problems)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
