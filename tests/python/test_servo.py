"""The servo joint (J = 0.01 kg m^2, b = 0.1 N m s/rad, |u| <= 2 N m, d = 0.5 cos(2 pi 2 t) N m,
theta_max = 1 rad, theta_ref = 1.5 rad, T_s = 1 ms) through DobsccServo and ServoPlant in fmpy
for 5 s: theta stays below theta_max at every plant sub-step, the joint settles close to the
limit, the estimate converges; SCC on the same plant crosses the limit. The native CLI agrees."""

import json
import subprocess

import pytest

from fmu_helpers import Log, Model, fmu_path, loop_step, outputs_of, start

T, STEPS = 0.001, 5000


def run(fmu_dir, mode=2, latency=0):
    cm, pm = Model(fmu_path(fmu_dir, "DobsccServo")), Model(fmu_path(fmu_dir, "ServoPlant"))
    log = Log()
    c = start(cm, log, params={"mode": mode, "latency_steps": latency})
    p = start(pm)
    names = outputs_of(pm)
    trace, t = [], 0.0
    for _ in range(STEPS):
        row = dict(zip(["u", *names], loop_step(cm, c, pm, p, t, T)))
        row.update(t=t, peak=p.getReal(pm.vr("theta_peak"))[0],
                   d_hat=c.getReal(cm.vr("d_hat"))[0], e_bound=c.getReal(cm.vr("e_bound"))[0],
                   qp_status=c.getInteger(cm.vr("qp_status"))[0])
        trace.append(row)
        t += T
    certified = c.getInteger(cm.vr("precondition_ok"))[0]
    trace.append({"t": t, "theta": p.getReal(pm.vr("theta"))[0], "final": True})
    for s in (c, p):
        s.terminate()
        s.freeInstance()
    for m in (cm, pm):
        m.close()
    return trace, certified, log


@pytest.mark.parametrize("latency", [0, 1])
def test_dobscc_keeps_the_joint_below_its_limit_at_every_substep(fmu_dir, latency):
    trace, certified, log = run(fmu_dir, latency=latency)
    final = trace.pop()["theta"]
    peak = max(r["peak"] for r in trace)
    assert peak <= 1.0, peak
    gap = (1.0 - final) / 1.0
    assert 0.0 <= gap < 0.02, f"steady gap {100 * gap:.3f} % of theta_max"
    assert certified == 1
    assert all(r["qp_status"] == 0 for r in trace)
    # The estimate converges to the true torque and stays within its certified bound.
    assert max(abs(r["d"] - r["d_hat"]) for r in trace if r["t"] >= 2.0) < 1e-3
    assert all(abs(r["d"] - r["d_hat"]) <= r["e_bound"] * (1 + 1e-9) + 1e-12 for r in trace)
    assert not [m for m in log.messages if m[0] >= 1], log.messages[:3]


def test_scc_without_the_observer_crosses_the_limit(fmu_dir):
    trace, certified, _ = run(fmu_dir, mode=0)
    trace.pop()
    peak = max(r["peak"] for r in trace)
    assert peak > 1.01, peak
    assert certified == 0


def test_native_cli_equals_the_fmus(fmu_dir, dobscc_cli):
    trace, _, _ = run(fmu_dir)
    final = trace.pop()["theta"]
    out = subprocess.run([dobscc_cli, "simulate", "--model", "servo", "--t-end", "5", "--json"],
                         check=True, capture_output=True, text=True).stdout
    native = json.loads(out)
    assert native["certified"] is True and native["qp_infeasible_steps"] == 0
    assert abs(native["max"]["theta_peak"] - max(r["peak"] for r in trace)) < 1e-12
    assert abs(native["final"]["theta"] - final) < 1e-12
    assert native["max"]["theta_peak"] <= 1.0
