#!/usr/bin/env python3
"""Instructions per controller step, counted by valgrind's callgrind (exact and repeatable where
wall time on a shared machine is not). Run by `scripts/bench` after building `dobscc` and the
`on_barrier` example in release; writes target/bench/instructions.md and prints it.

For every model of the CLI and every configuration, in mode scc and dobscc-sampled:
- run: the whole `dobscc simulate` of 20 s (ACC) or 5 s (servo), plant and I/O included, per step;
- controller: the same run collecting only inside the controller's step (sample and commit), per step;
- on the barrier: one sample whose certificate is active, evaluated 1,000 times (warm-started),
  per evaluation (examples/on_barrier.rs);
- second half: a run of t_end minus a run of t_end / 2, per step of the second half (the steady
  part of the run, without the start-up);
and, per column, beyond SCC = dobscc-sampled minus scc. Then the FMU boundary: DobsccAcc's
FMI 2.0 and 3.0 calls per sample (set the measurements, get u, step) from a C master
(benches/c/fmu_calls.c) fed the default run's measurements, against the native controller step
on the same samples.
"""

import csv
import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ET

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.join(ROOT, "target", "release", "dobscc")
ON_BARRIER = os.path.join(ROOT, "target", "release", "examples", "on_barrier")
OUT = os.path.join(ROOT, "target", "bench")
COUNT = 1000

# The controller's sample, evaluated and committed: the ACC's `DobsccController::step` (its
# native loop), the generic closed loop's `SampledController::step` for the other models.
ACC_SAMPLE = "*SampledController::step"
GENERIC_SAMPLE = "*SampledController::step"

# (model, configuration name, CLI arguments, run length s, period s, the sample's function)
CONFIGS = [
    ("acc", "defaults", [], 20.0, 0.01, ACC_SAMPLE),
    ("acc", "T_s=0.1", ["--set", "T_s=0.1"], 20.0, 0.1, ACC_SAMPLE),
    ("acc", "paper", ["--paper"], 20.0, 0.01, ACC_SAMPLE),
    ("servo", "defaults", ["--model", "servo"], 5.0, 0.001, GENERIC_SAMPLE),
    # The ACC through a powertrain (mode 2 only: no SCC run, no on-the-barrier sample).
    ("acc_lag", "defaults", ["--model", "acc_lag"], 20.0, 0.01, GENERIC_SAMPLE),
    ("acc_lag", "dead time 0.2 s", ["--model", "acc_lag", "--set", "input_delay=0.2"], 20.0, 0.01,
     GENERIC_SAMPLE),
    ("acc_lag", "dead time 0.5 s", ["--model", "acc_lag", "--set", "input_delay=0.5"], 20.0, 0.01,
     GENERIC_SAMPLE),
]

# Models certified in mode 2 only (their table rows have no SCC difference).
SAMPLED_ONLY = {"acc_lag"}


def callgrind(cmd, toggle=None):
    out = os.path.join(OUT, "callgrind.tmp")
    args = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}"]
    if toggle:
        args.append(f"--toggle-collect={toggle}")
    r = subprocess.run(args + cmd, capture_output=True, text=True, cwd=ROOT)
    if r.returncode != 0:
        sys.exit(f"bench_instructions: {' '.join(cmd)} failed:\n{r.stderr[-2000:]}")
    m = re.search(r"Collected : (\d+)", r.stderr)
    os.remove(out)
    return int(m.group(1))


def main():
    os.makedirs(OUT, exist_ok=True)
    rows = []
    for model, name, args, t_end, period, sample in CONFIGS:
        steps = round(t_end / period)
        counts = {}
        modes = ("dobscc-sampled",) if model in SAMPLED_ONLY else ("scc", "dobscc-sampled")
        for mode in modes:
            sim = [BIN, "simulate", *args, "--mode", mode, "--t-end", str(t_end), "--json"]
            run = callgrind(sim) / steps
            ctrl = callgrind(sim, sample) / steps
            if model in SAMPLED_ONLY:
                barrier = float("nan")
            else:
                barrier_cfg = "defaults" if model == "servo" else name
                barrier = callgrind([ON_BARRIER, model, barrier_cfg, mode, str(COUNT)],
                                    "*on_barrier*measured*") / COUNT
            # The steps of the second half alone: a run of t_end minus one of t_end / 2, per
            # step (start-up and the first samples' searches drop out).
            half = [BIN, "simulate", *args, "--mode", mode, "--t-end", str(t_end / 2), "--json"]
            late = (callgrind(sim) - callgrind(half)) / (steps - round(steps / 2))
            counts[mode] = (run, ctrl, barrier, late)
            print(f"{model} {name} {mode}: run {run:.0f}, controller {ctrl:.0f}, "
                  f"on the barrier {barrier:.0f}, second half {late:.0f} instructions per step",
                  flush=True)
        dob = counts["dobscc-sampled"]
        scc = counts.get("scc", (float("nan"),) * 4)
        rows.append((model, name, period, steps, dob, [d - s for d, s in zip(dob, scc)]))
    lines = [
        "| model | configuration | T_s (s) | whole run (per step, plant incl.) | "
        "controller along the run | controller on the barrier | beyond SCC: run | "
        "beyond SCC: on the barrier | beyond SCC: second half (t_end minus t_end / 2) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    def cell(x):
        return "-" if x != x else f"{x:,.0f}"

    for model, name, period, steps, dob, beyond in rows:
        lines.append(
            f"| {model} | {name} | {period:g} | {dob[0]:,.0f} ({dob[0] * steps / 1e6:.1f}M "
            f"per run) | {dob[1]:,.0f} | {cell(dob[2])} | {cell(beyond[0])} | {cell(beyond[2])} "
            f"| {cell(beyond[3])} |"
        )
    text = ("Instructions per step (callgrind), mode dobscc-sampled; beyond SCC = "
            "dobscc-sampled minus scc on the same plant.\n\n" + "\n".join(lines) + "\n")
    boundary = fmu_boundary()
    text += ("\nDobsccAcc through its FMU (a C master, the default run's 2,000 samples): "
             "instructions per sample\n\n| calls | per sample | over the native step |\n"
             "|---|---|---|\n" + "\n".join(boundary) + "\n")
    with open(os.path.join(OUT, "instructions.md"), "w") as f:
        f.write(text)
    print(text)


def fmu_boundary():
    """DobsccAcc's FMI calls per sample, FMI 2.0 and 3.0, and the native controller step on the
    same samples (the default 20 s run); lines of a markdown table."""
    master = os.path.join(OUT, "fmu_calls")
    subprocess.run(["cc", "-O2", "-o", master, os.path.join(ROOT, "benches", "c", "fmu_calls.c"),
                    "-ldl"], check=True)
    run_csv = os.path.join(OUT, "acc_default_run.csv")
    subprocess.run([BIN, "simulate", "--t-end", "20", "--csv", run_csv, "--json"], check=True,
                   capture_output=True, cwd=ROOT)
    with open(run_csv) as f:
        rows = list(csv.DictReader(f))
    samples = os.path.join(OUT, "acc_default_measurements.txt")
    with open(samples, "w") as f:
        f.writelines(f"{r['v']} {r['z']} {r['v_l']}\n" for r in rows)
    native = callgrind([BIN, "simulate", "--t-end", "20", "--json"], GENERIC_SAMPLE) / len(rows)
    lines = [f"| native controller step (`SampledController::step`) | {native:,.0f} | 1.00 |"]
    for version, files, lib, calls in (
            ("2.0", "fmu-files", "libdobscc_fmu.so", ("fmi2SetReal", "fmi2GetReal", "fmi2DoStep")),
            ("3.0", "fmu3-files", "libdobscc_fmu3.so",
             ("fmi3SetFloat64", "fmi3GetFloat64", "fmi3DoStep"))):
        exe = os.path.join(ROOT, "target", "release", files)
        xml = subprocess.run([exe, "DobsccAcc", "xml"], check=True, capture_output=True,
                             text=True).stdout
        root = ET.fromstring(xml)
        token = root.get("guid") or root.get("instantiationToken")
        vrs = {v.get("name"): v.get("valueReference") for v in root.iter()
               if v.get("valueReference") is not None}
        cmd = [master, version[0], os.path.join(ROOT, "target", "release", lib), token,
               ",".join(vrs[n] for n in ("v", "z", "v_l")), vrs["u"], "0.01", samples]
        out = os.path.join(OUT, "callgrind.tmp")
        args = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}"]
        args += [f"--toggle-collect={c}" for c in calls]
        r = subprocess.run(args + cmd, capture_output=True, text=True, cwd=ROOT)
        if r.returncode != 0:
            sys.exit(f"bench_instructions: {' '.join(cmd)} failed:\n{r.stderr[-2000:]}")
        os.remove(out)
        per = int(re.search(r"Collected : (\d+)", r.stderr).group(1)) / len(rows)
        print(f"FMI {version} calls per sample: {per:.0f} ({per / native:.2f}x the native step)",
              flush=True)
        lines.append(f"| FMI {version}: {', '.join(calls)} | {per:,.0f} | {per / native:.2f} |")
    return lines


if __name__ == "__main__":
    main()
