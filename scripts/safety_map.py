#!/usr/bin/env python3
"""Safety maps: a scenario grid or Monte Carlo sample, split into chunks, run on Dask
distributed with the native batch runner (`dobscc sweep`), or through the FMUs with fmpy
(`--engine fmu`, the cross-check). Writes OUT/results.csv, heat maps of min h between samples
over two axes per mode (h < 0 hatched) and of the conservativeness (final gap over the gap at
h = 0), and OUT/summary.md. A rerun with the same spec and output folder skips finished chunks.

    scripts/safety-map --preset smoke --out out/map-smoke --workers 2
    scripts/safety-map --spec my.json --out out/map --scheduler tcp://HOST:8786

A spec (JSON): {"model": "acc", "modes": [...], "t_end": 10, "chunk": 50, "x": "ctrl.T_s",
"y": "veh.dist_amp", "grid": {"ctrl.T_s": [0.01, 0.05], "veh.dist_amp": [0, 100, 200]},
"fixed": {"veh.v0": 20}, "sample": {"n": 100, "seed": 1, "uniform": {"veh.dist_phase": [0, 6.283]},
"choice": {"ctrl.T_s": [0.01, 0.1]}, "derived": {"veh.z0": "20 + 3 * v0"}}}
A sample draws each "uniform" name from its range and each "choice" name from its list; a
"derived" name is an expression of the drawn values, each by its last name component.
"model" is any registered model (`dobscc models`; the ACC when absent): its parameters are
ctrl.NAME and plant.NAME (veh.NAME for the ACC's vehicle). The conservativeness map (final gap
over the gap at h = 0) is the ACC's. A pair of FMUs of your own (docs/own-model.md):
`--pair CONTROLLER,PLANT --fmu-dir DIR` (or "pair": [CONTROLLER, PLANT] in the spec) runs them
with the FMU engine; min h is then the plant's lowest h between samples (its h_min output).

    scripts/safety-map --spec battery.json --pair BatteryController,BatteryPack \
        --fmu-dir target/battery-fmu --out out/map-battery
"""

import argparse
import csv
import hashlib
import io
import itertools
import json
import math
import os
import random
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

MODES = ["scc", "dobscc", "dobscc-sampled"]
PAPER = {"barrier": 0, "exo_bias": 0, "ctrl.a_lead_max": 3.0}

PRESETS = {
    # A few hundred short runs, under a minute on two workers.
    "smoke": {
        "modes": MODES, "t_end": 5.0, "chunk": 40, "fixed": {**PAPER, "veh.z0": 45.0},
        "x": "ctrl.T_s", "y": "veh.dist_amp",
        "grid": {"ctrl.T_s": [0.01, 0.02, 0.05, 0.1], "veh.dist_amp": [0, 50, 100, 150, 200],
                 "veh.dist_phase": [0.0, 1.6, 3.1, 4.7]},
    },
    # The paper scenario over T_s x amplitude, then over initial gap x initial speed.
    "paper": {
        "modes": MODES, "t_end": 20.0, "chunk": 60, "fixed": PAPER,
        "x": "ctrl.T_s", "y": "veh.dist_amp",
        "grid": {"ctrl.T_s": [0.001, 0.005, 0.01, 0.02, 0.05, 0.1],
                 "veh.dist_amp": [0, 25, 50, 75, 100, 125, 150, 175, 200]},
    },
    # The ACC through a powertrain: 2,000 seeded in-class runs (lag, dead time, mass, grade,
    # hills, gusts, lead profiles, speeds; docs/margin.md), a start inside the certified set.
    # |d| <= 2100 (0.07 + 0.03) + 80 = 290 kg, |d'| <= 69 + 50 kg/s.
    "acc-lag": {
        "model": "acc_lag", "modes": ["dobscc-sampled"], "t_end": 25.0, "chunk": 100,
        "x": "ctrl.T_s", "y": "input_delay",
        "fixed": {"ctrl.v_d": 35.0, "plant.gust_freq_max": 0.05},
        "sample": {
            "n": 2000, "seed": 2026,
            "choice": {"ctrl.T_s": [0.01, 0.05, 0.1], "input_delay": [0.0, 0.1, 0.2],
                       "plant.lead_profile": [1, 2, 3]},
            "uniform": {"plant.tau_act": [0.21, 0.49], "plant.m": [1500, 2100],
                        "plant.grade": [-0.07, 0.07], "plant.hill_amp": [0, 0.03],
                        "plant.hill_len": [200, 600], "plant.gust_amp": [0, 80],
                        "plant.gust_seed": [0, 999], "plant.brake_t0": [1, 8],
                        "plant.brake_decel": [1, 9], "plant.brake_ramp": [0.2, 2],
                        "plant.lead_accel": [0.5, 3], "plant.lead_hold": [0.5, 4],
                        "plant.v0": [5, 30], "plant.v_l0": [5, 30]},
            "derived": {"plant.z0": "20 + 2.5 * v0 + max(v0 * v0 / 15 - v_l0 * v_l0 / 18, 0)"
                                    " + 50 * input_delay",
                        "plant.gust_seed": "float(int(gust_seed))"},
        },
    },
    # The same under the ACC's class: a 200 kg harmonic at 1 Hz of any amplitude and phase on a
    # grade within the 100 kg bias bound (|grade| <= 0.04 at 2100 kg: 84 kg), no gusts or hills
    # (they are not harmonic), the controller's disturbance model 1.
    "acc-lag-harmonic": {
        "model": "acc_lag", "modes": ["dobscc-sampled"], "t_end": 25.0, "chunk": 100,
        "x": "ctrl.T_s", "y": "input_delay",
        "fixed": {"ctrl.v_d": 35.0, "ctrl.disturbance_model": 1, "ctrl.d_max": 200,
                  "ctrl.d_bias_max": 100, "ctrl.dd_max": 1256.6370614359173,
                  "ctrl.xi_err0_max": 200, "plant.d_max": 300},
        "sample": {
            "n": 2000, "seed": 5,
            "choice": {"ctrl.T_s": [0.01, 0.05, 0.1], "input_delay": [0.0, 0.1, 0.2],
                       "plant.lead_profile": [1, 2, 3]},
            "uniform": {"plant.tau_act": [0.21, 0.49], "plant.m": [1500, 2100],
                        "plant.grade": [-0.04, 0.04], "plant.dist_amp": [0, 200],
                        "plant.dist_phase": [0, 6.28], "plant.brake_t0": [1, 8],
                        "plant.brake_decel": [1, 9], "plant.brake_ramp": [0.2, 2],
                        "plant.lead_accel": [0.5, 3], "plant.lead_hold": [0.5, 4],
                        "plant.v0": [5, 30], "plant.v_l0": [5, 30]},
            "derived": {"plant.z0": "20 + 2.5 * v0 + max(v0 * v0 / 15 - v_l0 * v_l0 / 18, 0)"
                                    " + 50 * input_delay"},
        },
    },
    # A model of the registry other than the ACC: the DC motor of docs/own-model.md.
    "dc-motor": {
        "model": "dc_motor", "h_unit": "rad/s", "modes": MODES, "t_end": 1.0, "chunk": 24,
        "x": "ctrl.T_s", "y": "plant.dist_amp",
        "grid": {"ctrl.T_s": [0.0005, 0.001, 0.002], "plant.dist_amp": [0, 0.025, 0.05]},
    },
    "paper-start": {
        "modes": MODES, "t_end": 20.0, "chunk": 60, "fixed": PAPER,
        "x": "veh.z0", "y": "veh.v0",
        "grid": {"veh.z0": [40, 50, 60, 70, 80, 90, 100, 110, 120],
                 "veh.v0": [10, 14, 18, 22, 26, 30]},
    },
}

# The ACC's harmonic class with the mass known (1650 kg): the observer's estimate is the true
# disturbance, and the hold bound takes d' from the exosystem's forecast of it. The harmonic
# preset with the mass fixed and the grade up to the bias bound at 1650 kg (0.06).
_known = json.loads(json.dumps(PRESETS["acc-lag-harmonic"]))
_known["fixed"].update({"ctrl.m_min": 1650, "ctrl.m_max": 1650, "plant.m_min": 1650,
                        "plant.m": 1650})
_known["sample"]["seed"] = 8
del _known["sample"]["uniform"]["plant.m"]
_known["sample"]["uniform"]["plant.grade"] = [-0.06, 0.06]
PRESETS["acc-lag-harmonic-known"] = _known


def scenarios(spec):
    """The spec's rows: the grid (every combination) times the Monte Carlo sample."""
    grid = spec.get("grid", {})
    names = list(grid)
    combos = list(itertools.product(*(grid[n] for n in names))) or [()]
    sample = spec.get("sample")
    draws = [{}]
    if sample:
        rng = random.Random(sample.get("seed", 0))
        draws = []
        for _ in range(sample["n"]):
            draw = {k: rng.uniform(*v) for k, v in sample.get("uniform", {}).items()}
            draw.update({k: rng.choice(v) for k, v in sample.get("choice", {}).items()})
            for k, expr in sample.get("derived", {}).items():
                names = {name.split(".")[-1]: value for name, value in draw.items()}
                draw[k] = eval(expr, {"__builtins__": {}, "max": max, "min": min,
                                      "float": float, "int": int}, names)
            draws.append(draw)
    rows = []
    for mode in spec.get("modes", ["dobscc-sampled"]):
        for combo in combos:
            for draw in draws:
                row = {"mode": mode, "t_end": spec.get("t_end", 20.0), **spec.get("fixed", {}),
                       **dict(zip(names, combo)), **draw}
                if "model" in spec:
                    row["model"] = spec["model"]
                row["id"] = len(rows)
                rows.append(row)
    return rows


def to_csv(rows):
    cols = ["id"] + sorted({k for r in rows for k in r if k != "id"})
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=cols, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow(r)
    return buf.getvalue()


def run_chunk_native(binary, text):
    """One chunk through `dobscc sweep` on the worker (the binary's bytes or its path)."""
    import tempfile
    if isinstance(binary, bytes):
        path = os.path.join(tempfile.gettempdir(), f"dobscc-{hashlib.sha256(binary).hexdigest()[:16]}")
        if not os.path.exists(path):
            with open(path + ".tmp", "wb") as f:
                f.write(binary)
            os.chmod(path + ".tmp", 0o755)
            os.replace(path + ".tmp", path)
        binary = path
    with tempfile.TemporaryDirectory() as d:
        src, dst = os.path.join(d, "in.csv"), os.path.join(d, "out.csv")
        with open(src, "w") as f:
            f.write(text)
        r = subprocess.run([binary, "sweep", "--scenarios", src, "--out", dst, "--jobs", "1"],
                           capture_output=True, text=True)
        if r.returncode != 0:
            raise RuntimeError(r.stderr.strip())
        with open(dst) as f:
            return f.read()


def run_chunk_fmu(fmu_dir, text, pair=None):
    """One chunk through both FMUs with fmpy (scripts/cosim.py), in the native result schema;
    `pair` (controller, plant): two FMUs of `fmu_dir` by model name, not a registered model."""
    import cosim
    rows = list(csv.DictReader(io.StringIO(text)))
    out = []
    for r in rows:
        model = r.get("model") or ("pair" if pair else "acc")
        overrides = {k: float(v) for k, v in r.items()
                     if k not in ("id", "mode", "t_end", "model") and v != ""}
        T = overrides.pop("ctrl.T_s", 0.01 if model == "acc" else None)
        started = time.perf_counter()
        try:
            if model == "acc" and not pair:
                _, s = cosim.run(r["mode"], T, float(r["t_end"]), overrides, fmu_dir=fmu_dir)
                res = {"status": "ok", "error": "", "min_h": s["min_h"], "t_min_h": s["t_min_h"],
                       "final_v": s["final_v"], "final_z": s["final_z"],
                       "qp_infeasible_steps": s["qp_infeasible_steps"],
                       "e_bound_violations": s["e_bound_violations"],
                       "certified": int(s["certified"]), "h0": s["h0"]}
            else:
                _, rows_, s = cosim.run_pair(model, r["mode"], T, float(r["t_end"]), overrides,
                                             fmu_dir=fmu_dir, pair=pair)
                h = "ctrl_h" if "ctrl_h" in rows_[0] else "h"
                res = {"status": "ok", "error": "", "min_h": s["min_h"],
                       "qp_infeasible_steps": s["qp_infeasible_steps"],
                       "certified": int(s["certified"]), "h0": rows_[0][h]}
        except Exception as e:  # a refused configuration keeps its message
            res = {"status": "error", "error": str(e)}
        res["wall_time_s"] = time.perf_counter() - started
        out.append({**r, **({"ctrl.T_s": T} if T is not None else {}), **res})
    buf = io.StringIO()
    cols = list(out[0].keys()) if out else []
    for row in out:
        cols += [k for k in row if k not in cols]
    w = csv.DictWriter(buf, fieldnames=cols, lineterminator="\n")
    w.writeheader()
    for row in out:
        w.writerow(row)
    return buf.getvalue()


def gap_at_zero(row):
    """The gap at which h = 0 for the final speeds (the conservativeness reference)."""
    v, v_l = float(row["final_v"]), 14.0
    t_h, g, c_d = 1.8, 9.81, 1.0
    if float(row.get("barrier") or 1) == 0:
        return t_h * v + (v - v_l) ** 2 / (2 * c_d * g)
    b_e = c_d * g - g * 300.0 / 1650.0
    return 2.0 + t_h * v + v * v / (2 * b_e) - v_l * v_l / (2 * 9.0)


def parameter_units(binary, model="acc"):
    """{name: unit} of every parameter from `dobscc params --model` (ctrl.NAME, plant.NAME,
    veh.NAME and bare NAME, the controller's first), for the maps' axis labels."""
    try:
        text = subprocess.run([binary, "params", "--model", model], capture_output=True,
                              text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return {}
    units, prefix = {}, None
    for line in text.splitlines():
        if not line.startswith(" "):
            prefix = "ctrl." if line.startswith("controller") else "veh."
            continue
        parts = line.split(None, 3)
        if prefix and len(parts) >= 3 and parts[0] != "NAME":
            units[prefix + parts[0]] = parts[2]
            if prefix == "veh.":
                units["plant." + parts[0]] = parts[2]
            units.setdefault(parts[0], parts[2])
    return units


def pair_units(fmu_dir, pair):
    """{name: unit} of every parameter of a pair of FMUs, from their model descriptions."""
    from fmpy import read_model_description
    units = {}
    for prefix, name in zip(("ctrl.", "plant."), pair):
        md = read_model_description(os.path.join(fmu_dir, name + ".fmu"))
        for v in md.modelVariables:
            if v.causality == "parameter":
                unit = v.declaredType.unit if v.declaredType is not None and v.unit is None else v.unit
                units[prefix + v.name] = unit or "1"
                units.setdefault(v.name, unit or "1")
    return units


def pretty_unit(unit):
    """m/s2 -> m/s², N.s2/m2 -> N·s²/m², 1 -> dimensionless."""
    import re
    if unit in ("", "1"):
        return "1"
    sup = str.maketrans("0123456789-", "⁰¹²³⁴⁵⁶⁷⁸⁹⁻")
    return re.sub(r"(?<=[A-Za-z])(-?\d+)", lambda m: m.group(1).translate(sup), unit).replace(".", "·")


def axis_label(key, units):
    """`veh.dist_amp` -> `dist_amp, vehicle (kg)`."""
    owner = {"ctrl": "controller", "veh": "vehicle", "plant": "plant"}.get(key.split(".")[0]) \
        if "." in key else None
    name = key.split(".", 1)[-1]
    unit = units.get(key) or units.get(name)
    text = f"{name}, {owner}" if owner else name
    return f"{text} ({pretty_unit(unit)})" if unit is not None else text


def heat_maps(results, spec, out, units=None):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.patches  # noqa: F401
    import matplotlib.pyplot as plt
    import numpy as np
    xk, yk = spec["x"], spec["y"]
    ok = [r for r in results if r["status"] == "ok"]
    xs = sorted({float(r[xk]) for r in ok})
    ys = sorted({float(r[yk]) for r in ok})
    modes = [m for m in spec["modes"] if any(r["mode"] == m for r in ok)]
    units = units or {}
    plt.rcParams.update({"svg.hashsalt": "dobscc", "svg.fonttype": "none"})
    maps = [("min_h", "min h between samples, worst over the other axes", "heatmap_min_h.png",
             f"min h between samples ({pretty_unit(spec.get('h_unit', 'm'))})")]
    if spec.get("model", "acc") == "acc" and "pair" not in spec:
        maps.append(("ratio", "final gap / gap at h = 0", "heatmap_conservativeness.png",
                     "final gap / gap at h = 0 (1)"))
    for metric, title, fname, bar in maps:
        grids = {}
        for mode in modes:
            grid = np.full((len(ys), len(xs)), np.nan)
            for r in ok:
                if r["mode"] != mode:
                    continue
                i, j = ys.index(float(r[yk])), xs.index(float(r[xk]))
                value = float(r["min_h"]) if metric == "min_h" else float(r["final_z"]) / gap_at_zero(r)
                grid[i, j] = value if math.isnan(grid[i, j]) else min(grid[i, j], value)
            grids[mode] = grid
        # One colour scale for every panel of a figure: one colour, one value.
        every = np.concatenate([g[np.isfinite(g)] for g in grids.values()] or [np.zeros(1)])
        lim = max(1e-3, float(np.abs(every).max()) if every.size else 1e-3)
        fig, axes = plt.subplots(1, len(modes), figsize=(4.2 * len(modes), 3.8), squeeze=False)
        for ax, mode in zip(axes[0], modes):
            grid = grids[mode]
            if metric == "min_h":
                im = ax.imshow(grid, origin="lower", aspect="auto", cmap="RdBu",
                               norm=matplotlib.colors.SymLogNorm(1e-2, vmin=-lim, vmax=lim))
                for i, j in zip(*np.nonzero(grid < 0)):
                    ax.add_patch(matplotlib.patches.Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False,
                                                              hatch="xx", lw=0, color="k"))
                for r in ok:
                    if r["mode"] == mode and r.get("h0") not in ("", None) and float(r["h0"]) < 0:
                        ax.plot(xs.index(float(r[xk])), ys.index(float(r[yk])), "o", color="0.5",
                                ms=4)
            else:
                im = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis",
                               vmin=float(every.min()) if every.size else 0.0,
                               vmax=float(every.max()) if every.size else 1.0)
            ax.set_xticks(range(len(xs)), [f"{x:g}" for x in xs], rotation=45)
            ax.set_yticks(range(len(ys)), [f"{y:g}" for y in ys])
            ax.set_xlabel(axis_label(xk, units))
            ax.set_ylabel(axis_label(yk, units))
            ax.set_title(mode)
            fig.colorbar(im, ax=ax, label=bar)
        fig.suptitle(title + " (hatched: h < 0; dot: h(x0) < 0, outside the class)"
                     if metric == "min_h" else title)
        fig.tight_layout()
        fig.savefig(os.path.join(out, fname), dpi=100, metadata={"Software": None})
        fig.savefig(os.path.join(out, fname.replace(".png", ".svg")),
                    metadata={"Date": None, "Creator": None})
        plt.close(fig)


def summary(results, spec):
    unit = spec.get("h_unit", "m")
    lines = ["| mode | runs | refused | start outside the safe set (h(x0) < 0) | unsafe from h(x0) >= 0 "
             f"| with fallback | not certified | worst min h from h(x0) >= 0 ({unit}) |",
             "|---|---|---|---|---|---|---|---|"]
    worst_rows = []
    for mode in spec["modes"]:
        rs = [r for r in results if r["mode"] == mode]
        ran = [r for r in rs if r["status"] == "ok"]
        ok = [r for r in ran if float(r["h0"]) >= 0]
        if not rs:
            continue
        worst = min(ok, key=lambda r: float(r["min_h"])) if ok else None
        lines.append(f"| {mode} | {len(rs)} | {len(rs) - len(ran)} | {len(ran) - len(ok)} "
                     f"| {sum(float(r['min_h']) < 0 for r in ok)} "
                     f"| {sum(int(r['qp_infeasible_steps']) > 0 for r in ok)} "
                     f"| {sum(r['certified'] in ('0', 0) for r in ok)} "
                     f"| {float(worst['min_h']):+.4f} |" if worst else f"| {mode} | - |")
        if worst:
            params = {k: v for k, v in worst.items() if k not in RESULT_KEYS and k != "id" and v != ""}
            worst_rows.append(f"- {mode}: `{json.dumps(params)}`")
    return "\n".join(lines) + "\n\nWorst scenario per mode (a row to rerun with `dobscc sweep`):\n\n" + \
        "\n".join(worst_rows) + "\n"


RESULT_KEYS = {"status", "error", "min_h", "t_min_h", "final_v", "final_z", "min_z", "min_z_stopped",
               "qp_infeasible_steps", "e_bound_violations", "certified", "h0", "max_abs_e_after_2s",
               "t_recovered", "wall_time_s"}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", choices=sorted(PRESETS))
    ap.add_argument("--spec", help="JSON spec file (see the module docs)")
    ap.add_argument("--out", default=os.path.join("out", "safety-map"),
                    help="output folder (default out/safety-map)")
    ap.add_argument("--workers", type=int, default=2, help="LocalCluster workers (default 2)")
    ap.add_argument("--scheduler", help="tcp://HOST:PORT of an existing Dask scheduler")
    ap.add_argument("--engine", choices=["native", "fmu"], default=None,
                    help="native (dobscc sweep, the default) or fmu (fmpy; with --pair)")
    ap.add_argument("--fmu-dir", default=os.path.join(ROOT, "target", "fmu"))
    ap.add_argument("--pair", metavar="CONTROLLER,PLANT",
                    help="two FMUs of --fmu-dir by model name (a plant of your own): the FMU engine")
    ap.add_argument("--binary", default=os.path.join(ROOT, "target", "release", "dobscc"))
    a = ap.parse_args(argv)
    if bool(a.preset) == bool(a.spec):
        ap.error("give exactly one of --preset or --spec")
    spec = PRESETS[a.preset] if a.preset else json.load(open(a.spec))
    pair = tuple(n.strip() for n in a.pair.split(",")) if a.pair else spec.get("pair")
    if pair is not None:
        pair = tuple(pair)
        if len(pair) != 2 or not all(pair):
            ap.error(f"--pair expects CONTROLLER,PLANT, got {a.pair!r}")
        if a.engine == "native":
            ap.error("--pair runs FMUs of your own: the native engine knows only registered models")
        spec = {**spec, "pair": list(pair)}
        spec.pop("model", None)
    a.engine = a.engine or ("fmu" if pair else "native")
    rows = scenarios(spec)
    size = int(spec.get("chunk", 50))
    chunks = [rows[i:i + size] for i in range(0, len(rows), size)]
    key = hashlib.sha256(json.dumps([spec, a.engine], sort_keys=True).encode()).hexdigest()[:12]
    cdir = os.path.join(a.out, "chunks", key)
    os.makedirs(cdir, exist_ok=True)
    todo = [(i, c) for i, c in enumerate(chunks) if not os.path.exists(os.path.join(cdir, f"{i:05d}.csv"))]
    print(f"safety-map: {len(rows)} scenarios in {len(chunks)} chunks, {len(chunks) - len(todo)} "
          f"already done ({a.engine} engine)", file=sys.stderr, flush=True)
    if todo:
        from dask.distributed import Client, LocalCluster, as_completed
        cluster = None
        if a.scheduler:
            client = Client(a.scheduler)
        else:
            cluster = LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=True,
                                   dashboard_address=None, silence_logs=40)
            client = Client(cluster)
        try:
            if a.engine == "native":
                with open(a.binary, "rb") as f:
                    binary = f.read() if a.scheduler else a.binary
                shipped = client.scatter(binary, broadcast=True) if a.scheduler else binary
                futures = {client.submit(run_chunk_native, shipped, to_csv(c), pure=False): i
                           for i, c in todo}
            else:
                if not a.scheduler:
                    client.run(sys.path.insert, 0, os.path.dirname(os.path.abspath(__file__)))
                futures = {client.submit(run_chunk_fmu, a.fmu_dir, to_csv(c), pair, pure=False): i
                           for i, c in todo}
            done = 0
            started = time.perf_counter()
            for fut in as_completed(futures):
                text = fut.result()
                i = futures[fut]
                with open(os.path.join(cdir, f"{i:05d}.csv.tmp"), "w") as f:
                    f.write(text)
                os.replace(os.path.join(cdir, f"{i:05d}.csv.tmp"), os.path.join(cdir, f"{i:05d}.csv"))
                done += 1
                bar = "#" * (30 * done // len(todo))
                print(f"\rsafety-map: [{bar:<30}] {done}/{len(todo)} chunks", end="", file=sys.stderr,
                      flush=True)
            elapsed = time.perf_counter() - started
            n_run = sum(len(c) for _, c in todo)
            print(f"\nsafety-map: {n_run} scenarios in {elapsed:.2f} s on the cluster "
                  f"({n_run / elapsed:.1f} scenarios/s)", file=sys.stderr)
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    results = []
    for i in range(len(chunks)):
        with open(os.path.join(cdir, f"{i:05d}.csv")) as f:
            results.extend(csv.DictReader(f))
    results.sort(key=lambda r: int(r["id"]))
    cols = []
    for r in results:
        cols += [k for k in r if k not in cols]
    with open(os.path.join(a.out, "results.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols, lineterminator="\n")
        w.writeheader()
        w.writerows(results)
    units = (pair_units(a.fmu_dir, pair) if pair
             else parameter_units(a.binary, spec.get("model", "acc")))
    heat_maps(results, spec, a.out, units)
    text = summary(results, spec)
    with open(os.path.join(a.out, "summary.md"), "w") as f:
        f.write(text)
    print(text, end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
