#!/usr/bin/env python3
"""Peer benchmark, Python side (run by scripts/bench in its own venv, .venv-bench), one harness
for every solver:

- the QP instances recorded by `cargo bench --bench qp_peers` (all of them, for every solver:
  SCC instances from the paper's configuration and default-mode instances whose CBF row is the
  hold certificate's certified interval), solved by dobscc's exact solver and Clarabel (Rust,
  through the C API: per call and set up once and updated), cvxpy (parameters, Clarabel as its
  solver), OSQP (set up once, q/A/l/u updated, warm-started), DAQP, quadprog and Clarabel's Python
  package (set up once, updated); every tolerance-based solver at the same target, 1e-9 (gap and
  feasibility); each call timed alone with `time.perf_counter` (median), the problem data built
  before the clock starts; the error against an independent reference, quadprog (an exact
  active-set method), per source;
- the whole controller step (observer, envelope, certificate, QP) through the C API per call
  along a default run and a paper run, against CBFpy's CLF-CBF controller per call on its own ACC
  demo (JAX_ENABLE_X64, elastiqp);
- the fmpy per-step split, the sweep throughput and the Dask map.

Writes target/bench/peers.md and target/bench/peers.png. Every solver gets the same scaled
problem (u in units of m g), variables x = [u/(m g), delta]: minimise 1/2 x'Px + q'x subject to
the CBF row, the CLF row with slack and the input bounds.
"""

import csv
import ctypes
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
LIB = os.path.join(ROOT, "target", "release", "libdobscc_fmu.so")
SCALE = 1650.0 * 9.81
TOL = 1e-9
FIELDS = ("h_weight", "u_ref", "mu", "cbf_a", "cbf_b", "clf_a", "clf_b", "u_lo", "u_hi")


def load():
    with open(os.path.join(OUT, "qp_instances.csv")) as f:
        return [{k: (v if k == "source" else float(v)) for k, v in r.items()}
                for r in csv.DictReader(f)]


def matrices(r):
    s = SCALE
    P = np.diag([2 * r["h_weight"] * s * s, 2 * r["mu"]])
    q = np.array([-2 * r["h_weight"] * s * r["u_ref"], 0.0])
    # G x <= g; an absent CBF row (cbf_b = -inf) is 0 <= 1.
    G = np.array([[-r["cbf_a"] * s, 0.0], [r["clf_a"] * s, -1.0], [1.0, 0.0], [-1.0, 0.0]])
    g = np.array([-r["cbf_b"], r["clf_b"], r["u_hi"] / s, -r["u_lo"] / s])
    if not np.isfinite(g[0]):
        G[0], g[0] = 0.0, 1.0
    norm = np.maximum(np.abs(G).max(axis=1), 1e-300)
    norm[0] = norm[0] if G[0].any() else 1.0
    return P, q, G / norm[:, None], g / norm


class CApi:
    """The C API of libdobscc_fmu through ctypes (the Rust solvers and the controller step)."""

    class Qp(ctypes.Structure):
        _fields_ = [(f, ctypes.c_double) for f in FIELDS]

    def __init__(self):
        self.lib = ctypes.CDLL(LIB)
        L = self.lib
        L.dobscc_qp_solver_new.argtypes = [ctypes.c_int, ctypes.c_double, ctypes.c_double,
                                           ctypes.POINTER(ctypes.c_void_p)]
        L.dobscc_qp_solve.argtypes = [ctypes.c_void_p, ctypes.POINTER(self.Qp)] + \
            [ctypes.POINTER(ctypes.c_double)] * 2 + [ctypes.POINTER(ctypes.c_int)]
        L.dobscc_qp_solver_free.argtypes = [ctypes.c_void_p]
        L.dobscc_model_controller_new.argtypes = [
            ctypes.c_char_p, ctypes.POINTER(ctypes.c_char_p), ctypes.POINTER(ctypes.c_double),
            ctypes.c_size_t, ctypes.POINTER(ctypes.c_void_p), ctypes.c_char_p, ctypes.c_size_t]
        L.dobscc_controller_step.argtypes = [ctypes.c_void_p] + [ctypes.c_double] * 4 + \
            [ctypes.c_void_p]
        L.dobscc_controller_free.argtypes = [ctypes.c_void_p]

    def qp_solver(self, kind):
        handle = ctypes.c_void_p()
        if self.lib.dobscc_qp_solver_new(kind, SCALE, TOL, ctypes.byref(handle)) != 0:
            raise RuntimeError(f"dobscc_qp_solver_new({kind}) failed")
        u, d, st = ctypes.c_double(), ctypes.c_double(), ctypes.c_int()
        solve_c = self.lib.dobscc_qp_solve
        refs = (ctypes.byref(u), ctypes.byref(d), ctypes.byref(st))

        def solve(data):
            solve_c(handle, ctypes.byref(data), *refs)
            return u.value if st.value == 0 else None
        return solve

    def controller(self, params):
        names = (ctypes.c_char_p * len(params))(*[k.encode() for k in params])
        values = (ctypes.c_double * len(params))(*params.values())
        handle, err = ctypes.c_void_p(), ctypes.create_string_buffer(256)
        if self.lib.dobscc_model_controller_new(b"acc", names, values, len(params),
                                                ctypes.byref(handle), err, 256) != 0:
            raise RuntimeError(err.value.decode())
        return handle


def c_data(r):
    return CApi.Qp(*[r[f] for f in FIELDS])


def timed(fn, instances, prepare, reference):
    """Median time per call (s) and, per source, max |u - u_quadprog|, over the instances; the
    problem data are prepared before the clock starts."""
    times, worst, failed = [], {}, 0
    for r, ref in zip(instances, reference):
        data = prepare(r)
        t0 = time.perf_counter()
        u = fn(data)
        times.append(time.perf_counter() - t0)
        if u is None or not np.isfinite(u):
            failed += 1
        elif ref is not None:
            worst[r["source"]] = max(worst.get(r["source"], 0.0), abs(u - ref))
    return float(np.median(times)), worst, failed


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
        prob.solve(solver=cp.CLARABEL, tol_gap_abs=TOL, tol_gap_rel=TOL, tol_feas=TOL)
        return None if x.value is None else x.value[0] * SCALE
    return f"cvxpy {cp.__version__} (parameters, Clarabel)", solve


def csc_dense(M):
    """A CSC matrix with every entry stored (explicit zeros kept), so updates keep the pattern."""
    import scipy.sparse as sp
    rows, cols = M.shape
    return sp.csc_matrix((M.flatten(order="F"), np.tile(np.arange(rows), cols),
                          np.arange(0, rows * cols + 1, rows)), shape=M.shape)


def solver_osqp():
    import osqp
    import scipy.sparse as sp
    state = {}
    lo = np.full(4, -np.inf)

    def solve(data):
        Pm, qv, Gm, gv = data
        if "m" not in state:
            m = osqp.OSQP()
            m.setup(sp.csc_matrix(np.diag(np.diag(Pm))), qv, csc_dense(Gm), lo, gv, verbose=False,
                    eps_abs=TOL, eps_rel=TOL, polishing=True, warm_starting=True)
            state["m"], state["P"] = m, np.diag(Pm).copy()
        else:
            # P only when it changed: OSQP 1.1's update with an unchanged Px corrupts the problem.
            if not np.array_equal(np.diag(Pm), state["P"]):
                state["m"].update(Px=np.diag(Pm).copy())
                state["P"] = np.diag(Pm).copy()
            state["m"].update(q=qv, Ax=Gm.flatten(order="F"), l=lo, u=gv)
        res = state["m"].solve()
        return None if res.x is None or res.x[0] is None else res.x[0] * SCALE
    return f"OSQP {osqp.__version__} (set up once, updated, warm start, polish)", solve


def solver_daqp():
    import daqp

    def solve(data):
        Pm, qv, Gm, gv = data
        x, _, flag, _ = daqp.solve(Pm, qv, Gm, gv, np.full(4, -1e30), np.zeros(4, dtype=np.intc))
        return x[0] * SCALE if flag >= 1 else None
    return "DAQP (per call)", solve


def quadprog_solve(data):
    import quadprog
    Pm, qv, Gm, gv = data
    try:
        x = quadprog.solve_qp(Pm, -qv, -Gm.T, -gv)[0]
    except ValueError:
        return None
    return x[0] * SCALE


def solver_clarabel():
    import clarabel
    import scipy.sparse as sp
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.presolve_enable = False
    settings.tol_gap_abs = settings.tol_gap_rel = settings.tol_feas = TOL
    settings.tol_ktratio = 100 * TOL
    state = {}

    def solve(data):
        Pm, qv, Gm, gv = data
        if "s" not in state:
            P = sp.csc_matrix((np.diag(Pm), [0, 1], [0, 1, 2]), shape=(2, 2))
            state["s"] = clarabel.DefaultSolver(P, qv, csc_dense(Gm), gv,
                                                [clarabel.NonnegativeConeT(4)], settings)
        else:
            state["s"].update(P=np.diag(Pm).copy(), q=qv, A=Gm.flatten(order="F"), b=gv)
        sol = state["s"].solve()
        return sol.x[0] * SCALE if str(sol.status).startswith(("Solved", "AlmostSolved")) else None
    return f"Clarabel {clarabel.__version__} (Python, set up once, updated)", solve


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
    return float(np.median(times)), "CBFpy (JAX, elastiqp), its ACC demo, per call from Python"


def harness_floor(api):
    """Median time of a ctypes call into the library that does no work: the harness's own cost
    in every Rust row (the Python solvers pay their own binding's)."""
    f = api.lib.dobscc_output_count
    times = []
    for _ in range(8000):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def dobscc_steps(api):
    """Median time per `dobscc_controller_step` call from Python along the recorded default and
    paper runs (the same harness as CBFpy)."""
    with open(os.path.join(OUT, "step_states.csv")) as f:
        rows = list(csv.DictReader(f))
    configs = {"defaults": {}, "paper": {"barrier": 0.0, "exo_bias": 0.0, "a_lead_max": 3.0}}
    result = {}
    buf = ctypes.create_string_buffer(256)
    for name, params in configs.items():
        handle = api.controller(params)
        times = []
        for r in (r for r in rows if r["run"] == name):
            args = [float(r[k]) for k in ("t", "v", "z", "v_l")]
            t0 = time.perf_counter()
            api.lib.dobscc_controller_step(handle, *args, buf)
            times.append(time.perf_counter() - t0)
        api.lib.dobscc_controller_free(handle)
        result[name] = float(np.median(times))
    return result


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
    qps = load()
    api = CApi()
    prepared = [matrices(r) for r in qps]
    reference = [quadprog_solve(d) for d in prepared]
    sources = sorted({r["source"] for r in qps})
    exact = [r["u_exact"] for r in qps]
    ref_vs_exact = {s: max(abs(a - b) for r, a, b in zip(qps, reference, exact)
                           if r["source"] == s and a is not None) for s in sources}
    print(f"bench: quadprog against dobscc exact: {ref_vs_exact}", file=sys.stderr)
    rows = []
    makers = [
        (lambda: ("dobscc exact (Rust, C API)", api.qp_solver(0)), c_data),
        (lambda: ("Clarabel 0.10 (Rust, C API, per call)", api.qp_solver(1)), c_data),
        (lambda: ("Clarabel 0.10 (Rust, C API, set up once, updated)", api.qp_solver(2)), c_data),
        (solver_cvxpy, matrices), (solver_osqp, matrices), (solver_daqp, matrices),
        (lambda: ("quadprog (per call; the reference)", quadprog_solve), matrices),
        (solver_clarabel, matrices),
    ]
    for make, prepare in makers:
        try:
            name, fn = make()
        except Exception as e:  # noqa: BLE001
            print(f"bench: skipped a solver: {e}", file=sys.stderr)
            continue
        med, worst, failed = timed(fn, qps, prepare, reference)
        rows.append((name, med, worst, failed))
        print(f"bench: {name}: {med * 1e6:.2f} us, max |u - u_quadprog| {worst}", file=sys.stderr,
              flush=True)
    counts = {s: sum(r["source"] == s for r in qps) for s in sources}
    head = " | ".join(f"max \\|u - u_quadprog\\|, {s} (N)" for s in sources)
    lines = [f"All {len(qps)} instances for every solver ("
             + ", ".join(f"{n} {s}" for s, n in counts.items())
             + f"); tolerance-based solvers at {TOL:g}; each call timed alone from Python "
             "(median), the Rust solvers through the C API (ctypes).", "",
             f"| QP solver | time per call | {head} | no solution |",
             "|---|---|" + "---|" * len(sources) + "---|"]
    for name, med, worst, failed in rows:
        errs = " | ".join(f"{worst.get(s, float('nan')):.2g}" for s in sources)
        lines.append(f"| {name} | {med * 1e6:.1f} us | {errs} | {failed} |")
    floor = harness_floor(api)
    lines.append(f"| (the harness alone: a C API call that does no work, `dobscc_output_count`) "
                 f"| {floor * 1e6:.2f} us | " + " | ".join("-" for _ in sources) + " | - |")
    steps = dobscc_steps(api)
    cbf, cbf_name = cbfpy_step()
    lines += ["", "| whole controller step, per call from Python | median |", "|---|---|",
              f"| dobscc (observer, envelope, certificate, QP; C API), along the default run | {steps['defaults'] * 1e6:.2f} us |",
              f"| dobscc, along the paper run (paper configuration) | {steps['paper'] * 1e6:.2f} us |"]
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
    names = [r[0] for r in rows] + ([cbf_name] if cbf else []) + ["dobscc controller step (defaults)"]
    values = [r[1] * 1e6 for r in rows] + ([cbf * 1e6] if cbf else []) + [steps["defaults"] * 1e6]
    fig, ax = plt.subplots(figsize=(9, 4.5))
    ax.barh(names, values, color=["tab:blue" if "dobscc" in n else "tab:gray" for n in names])
    ax.set_xscale("log")
    ax.set_xlabel("median time per call from Python (µs, log scale)")
    ax.invert_yaxis()
    fig.tight_layout()
    fig.savefig(os.path.join(OUT, "peers.png"), dpi=100)
    return 0


if __name__ == "__main__":
    sys.exit(main())
