#!/usr/bin/env python3
"""Peer benchmark, Python side (run by scripts/bench in its own venv, .venv-bench): the 10,000
QP instances recorded by `cargo bench --bench qp_peers` solved with the Python solvers a user
would pick (cvxpy with its default solver and parameters, OSQP set up once and updated, DAQP,
quadprog, Clarabel's Python package), the whole controller step against CBFpy on its own ACC demo
(CLF-CBF, JAX_ENABLE_X64, elastiqp backend), the fmpy per-step cost split into controller and
master time, and the sweep throughput. Writes target/bench/peers.md and target/bench/peers.png.

Every solver gets the same scaled problem (u in units of m g), variables x = [u/(m g), delta]:
minimise 1/2 x'Px + q'x subject to the CBF row, the CLF row with slack and the input bounds.
"""

import csv
import json
import os
import subprocess
import sys
import time

os.environ.setdefault("JAX_ENABLE_X64", "True")
os.environ.setdefault("JAX_PLATFORMS", "cpu")
os.environ.setdefault("XLA_FLAGS", "--xla_cpu_multi_thread_eigen=false")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "target", "bench")
SCALE = 1650.0 * 9.81


def load():
    with open(os.path.join(OUT, "qp_instances.csv")) as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


def matrices(r):
    s = SCALE
    P = np.diag([2 * r["h_weight"] * s * s, 2 * r["mu"]])
    q = np.array([-2 * r["h_weight"] * s * r["u_ref"], 0.0])
    # G x <= g
    G = np.array([[-r["cbf_a"] * s, 0.0], [r["clf_a"] * s, -1.0], [1.0, 0.0], [-1.0, 0.0]])
    g = np.array([-r["cbf_b"], r["clf_b"], r["u_hi"] / s, -r["u_lo"] / s])
    norm = np.maximum(np.abs(G).max(axis=1), 1e-300)
    return P, q, G / norm[:, None], np.clip(g / norm, -1e20, 1e20)


def timed(fn, instances, limit=None):
    """Median time per solve (s) and max |u - u_exact| over the instances with a solution. The
    problem matrices are built before the clock starts: only the solver's own work is timed."""
    times, worst, failed = [], 0.0, 0
    for r in instances[:limit]:
        data = matrices(r)
        t0 = time.perf_counter()
        u = fn(data)
        times.append(time.perf_counter() - t0)
        if u is None or not np.isfinite(u):
            failed += 1
        elif np.isfinite(r["u_exact"]):
            worst = max(worst, abs(u - r["u_exact"]))
    return float(np.median(times)), worst, failed, len(times)


def solver_cvxpy():
    import cvxpy as cp
    x = cp.Variable(2)
    P = cp.Parameter(2, nonneg=True)
    q = cp.Parameter(2)
    G = cp.Parameter((4, 2))
    g = cp.Parameter(4)
    prob = cp.Problem(cp.Minimize(0.5 * (P[0] * cp.square(x[0]) + P[1] * cp.square(x[1])) + q @ x),
                      [G @ x <= g])

    def solve(data):
        Pm, qv, Gm, gv = data
        P.value, q.value, G.value, g.value = np.diag(Pm), qv, Gm, gv
        prob.solve()
        return None if x.value is None else x.value[0] * SCALE
    return f"cvxpy {cp.__version__} (default solver)", solve


def solver_osqp():
    import osqp
    import scipy.sparse as sp
    state = {}

    def solve(data):
        Pm, qv, Gm, gv = data
        Px, Ax = np.diag(Pm), Gm.flatten(order="F")
        lo = np.full(4, -np.inf)
        if "m" not in state:
            m = osqp.OSQP()
            A = sp.csc_matrix((Ax + 0.0, np.tile(np.arange(4), 2), [0, 4, 8]), shape=(4, 2))
            P = sp.csc_matrix((Px, [0, 1], [0, 1, 2]), shape=(2, 2))
            m.setup(P, qv, A, lo, gv, verbose=False)
            state["m"] = m
        else:
            state["m"].update(Px=Px, q=qv, Ax=Ax, l=lo, u=gv)
        res = state["m"].solve()
        return None if res.x is None or res.x[0] is None else res.x[0] * SCALE
    return f"OSQP {osqp.__version__} (defaults, set up once, updated)", solve


def solver_daqp():
    import daqp

    def solve(data):
        Pm, qv, Gm, gv = data
        x, _, flag, _ = daqp.solve(Pm, qv, Gm, gv, np.full(4, -1e30), np.zeros(4, dtype=np.intc))
        return x[0] * SCALE if flag >= 1 else None
    return "DAQP", solve


def solver_quadprog():
    import quadprog

    def solve(data):
        Pm, qv, Gm, gv = data
        try:
            x = quadprog.solve_qp(Pm, -qv, -Gm.T, -gv)[0]
        except ValueError:
            return None
        return x[0] * SCALE
    return "quadprog", solve


def solver_clarabel():
    import clarabel
    import scipy.sparse as sp
    settings = clarabel.DefaultSettings()
    settings.verbose = False

    def solve(data):
        Pm, qv, Gm, gv = data
        s = clarabel.DefaultSolver(sp.csc_matrix(np.triu(Pm)), qv, sp.csc_matrix(Gm), gv,
                                   [clarabel.NonnegativeConeT(4)], settings)
        sol = s.solve()
        return sol.x[0] * SCALE if str(sol.status).startswith(("Solved", "AlmostSolved")) else None
    return f"Clarabel {clarabel.__version__} (Python, built per call)", solve


def cbfpy_step():
    """The median time of one CBFpy CLF-CBF controller call on its own ACC demo, or a reason."""
    try:
        import types
        sys.modules.setdefault("pygame", types.ModuleType("pygame"))  # the demo's window only
        import jax
        import jax.numpy as jnp
        from cbfpy.cbfs.clf_cbf import CLFCBF
        from cbfpy.examples.adaptive_cruise_control_demo import ACCConfig
    except Exception as e:  # noqa: BLE001
        return None, f"CBFpy not available ({type(e).__name__}: {e})"
    c = CLFCBF.from_config(ACCConfig())
    zd = jnp.array([24.0, 14.0, 100.0])
    states = [jnp.array([20.0 - 0.003 * k, 14.0, 100.0 - 0.05 * k]) for k in range(2000)]
    jax.block_until_ready(c.controller(states[0], zd))
    times = []
    for z in states:
        t0 = time.perf_counter()
        jax.block_until_ready(c.controller(z, zd))
        times.append(time.perf_counter() - t0)
    return float(np.median(times)), "CBFpy (JAX, elastiqp), its ACC demo"


def fmpy_split():
    """Per step of the fmpy loop: time inside the controller FMU's calls against the rest."""
    sys.path.insert(0, os.path.join(ROOT, "scripts"))
    import cosim
    ctrl = cosim.Fmu(os.path.join(ROOT, "target", "fmu", "DobsccAcc.fmu"), "c")
    plant = cosim.Fmu(os.path.join(ROOT, "target", "fmu", "AccVehicle.fmu"), "p")
    for f in (ctrl, plant):
        f.instantiate()
        f.slave.setupExperiment(startTime=0.0)
        f.slave.enterInitializationMode()
        f.slave.exitInitializationMode()
    vin = [ctrl.vars[n].valueReference for n in ("v", "z", "v_l")]
    vu = [ctrl.vars["u"].valueReference]
    pout = [plant.vars[n].valueReference for n in ("v", "z", "v_l")]
    pu = [plant.vars["u"].valueReference]
    t, in_ctrl, start = 0.0, 0.0, time.perf_counter()
    steps = 2000
    for _ in range(steps):
        x = plant.slave.getReal(pout)
        t0 = time.perf_counter()
        ctrl.slave.setReal(vin, x)
        u = ctrl.slave.getReal(vu)
        ctrl.slave.doStep(t, 0.01)
        in_ctrl += time.perf_counter() - t0
        plant.slave.setReal(pu, u)
        plant.slave.doStep(t, 0.01)
        t += 0.01
    total = time.perf_counter() - start
    for f in (ctrl, plant):
        f.slave.terminate()
        f.slave.freeInstance()
    return total / steps, in_ctrl / steps


def sweep_throughput():
    """Scenarios per second of `dobscc sweep` at 1 and 2 jobs on the paper preset's grid, and
    the per-scenario cost through the FMUs (the smoke preset, --engine fmu) against native."""
    sys.path.insert(0, os.path.join(ROOT, "scripts"))
    import safety_map
    import tempfile
    rows = safety_map.scenarios(safety_map.PRESETS["paper"])
    binary = os.path.join(ROOT, "target", "release", "dobscc")
    out = {}
    with tempfile.TemporaryDirectory() as d:
        src = os.path.join(d, "in.csv")
        with open(src, "w") as f:
            f.write(safety_map.to_csv(rows))
        for jobs in (1, 2):
            t0 = time.perf_counter()
            subprocess.run([binary, "sweep", "--scenarios", src, "--out", os.path.join(d, "o.csv"),
                            "--jobs", str(jobs)], check=True)
            out[jobs] = len(rows) / (time.perf_counter() - t0)
        smoke = safety_map.scenarios(safety_map.PRESETS["smoke"])[:60]
        text = safety_map.to_csv(smoke)
        t0 = time.perf_counter()
        safety_map.run_chunk_native(binary, text)
        native = time.perf_counter() - t0
        t0 = time.perf_counter()
        safety_map.run_chunk_fmu(os.path.join(ROOT, "target", "fmu"), text)
        fmu = time.perf_counter() - t0
    return out[1], out[2], fmu / native, len(rows)


def dask_throughput():
    """Scenarios per second of scripts/safety-map (Dask LocalCluster, native runner, cluster
    start included) with 1 and 2 workers on the same spec, run with the test venv's python."""
    import tempfile
    py = os.path.join(ROOT, ".venv", "bin", "python")
    if not os.path.exists(py):
        return None
    spec = {"modes": ["dobscc-sampled"], "t_end": 20.0, "chunk": 12,
            "fixed": {"barrier": 0, "exo_bias": 0, "ctrl.a_lead_max": 3.0},
            "x": "ctrl.T_s", "y": "veh.dist_amp",
            "grid": {"ctrl.T_s": [0.005, 0.01, 0.02, 0.05], "veh.dist_amp": list(range(0, 201, 25)),
                     "veh.dist_phase": [0.0, 0.8, 1.6, 2.4, 3.1, 3.9, 4.7, 5.5]}}
    rates = {}
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "spec.json")
        with open(path, "w") as f:
            json.dump(spec, f)
        for workers in (1, 2):
            r = subprocess.run([py, os.path.join(ROOT, "scripts", "safety_map.py"), "--spec", path,
                                "--out", os.path.join(d, f"w{workers}"), "--workers", str(workers)],
                               check=True, capture_output=True, text=True)
            line = [x for x in r.stderr.splitlines() if "scenarios/s" in x][-1]
            rates[workers] = float(line.rsplit("(", 1)[1].split()[0])
    return rates[1], rates[2]


def main():
    with open(os.path.join(OUT, "qp_rust.json")) as f:
        rust = json.load(f)
    qps = load()
    rows = [("dobscc exact (Rust)", rust["exact_ns"] * 1e-9, 0.0, 0, len(qps)),
            ("Clarabel 0.10 (Rust, built per call)", rust["clarabel_per_call_ns"] * 1e-9,
             rust["clarabel_per_call_max_du"], 0, len(qps)),
            ("Clarabel 0.10 (Rust, set up once, updated, presolve off)",
             rust["clarabel_updated_ns"] * 1e-9, rust["clarabel_updated_max_du"], 0, len(qps))]
    for make, limit in ((solver_cvxpy, 1000), (solver_osqp, None), (solver_daqp, None),
                        (solver_quadprog, None), (solver_clarabel, 2000)):
        try:
            name, fn = make()
        except Exception as e:  # noqa: BLE001
            print(f"bench: skipped {make.__name__}: {e}", file=sys.stderr)
            continue
        med, du, failed, n = timed(fn, qps, limit)
        rows.append((name, med, du, failed, n))
        print(f"bench: {name}: {med * 1e6:.2f} us, max |du| {du:.3g} N", file=sys.stderr, flush=True)
    lines = ["| QP solver (same instances, scaled) | instances | time per solve (Rust: mean per pass, median of 5; Python: median) | max \\|u - u_exact\\| (N) | no solution |",
             "|---|---|---|---|---|"]
    for name, med, du, failed, n in rows:
        lines.append(f"| {name} | {n} | {med * 1e6:.3f} us | {du:.3g} | {failed} |")
    cbf, cbf_name = cbfpy_step()
    lines += ["", "| whole controller step | median |", "|---|---|",
              f"| dobscc sampled-data DOBSCC (observer, envelope, certificate, QP), mean along the paper run | {rust['controller_step_ns'] / 1e3:.2f} us |"]
    lines.append(f"| {cbf_name} | {cbf * 1e6:.1f} us |" if cbf else f"| {cbf_name} | skipped |")
    total, ctrl = fmpy_split()
    lines += ["", "| fmpy loop, per step | time |", "|---|---|",
              f"| whole step (both FMUs, Python master) | {total * 1e6:.1f} us |",
              f"| inside the controller FMU's calls (set inputs, read u, doStep) | {ctrl * 1e6:.1f} us |",
              f"| the rest (plant FMU, Python, fmpy) | {(total - ctrl) * 1e6:.1f} us |"]
    one, two, fmu_ratio, n = sweep_throughput()
    lines += ["", "| sweep | value |", "|---|---|",
              f"| `dobscc sweep`, {n} paper-preset scenarios, 1 job | {one:.1f} scenarios/s |",
              f"| same, 2 jobs | {two:.1f} scenarios/s ({two / one:.2f}x) |",
              f"| FMU engine (fmpy) over native, smoke scenarios | {fmu_ratio:.0f}x slower |"]
    dask = dask_throughput()
    if dask:
        lines.append(f"| scripts/safety-map (Dask LocalCluster, 288 scenarios, chunk phase), 1 worker "
                     f"| {dask[0]:.1f} scenarios/s |")
        lines.append(f"| same, 2 workers | {dask[1]:.1f} scenarios/s ({dask[1] / dask[0]:.2f}x) |")
    text = "\n".join(lines) + "\n"
    with open(os.path.join(OUT, "peers.md"), "w") as f:
        f.write(text)
    print(text)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    names = [r[0] for r in rows] + ([cbf_name] if cbf else []) + ["dobscc controller step"]
    values = [r[1] * 1e6 for r in rows] + ([cbf * 1e6] if cbf else []) + [rust["controller_step_ns"] / 1e3]
    fig, ax = plt.subplots(figsize=(9, 4.5))
    ax.barh(names, values, color=["tab:blue" if "dobscc" in n else "tab:gray" for n in names])
    ax.set_xscale("log")
    ax.set_xlabel("median time per call (us, log scale)")
    ax.invert_yaxis()
    fig.tight_layout()
    fig.savefig(os.path.join(OUT, "peers.png"), dpi=100)
    return 0


if __name__ == "__main__":
    sys.exit(main())
