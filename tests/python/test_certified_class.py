"""The certified class through both FMUs (fmpy loop), h checked at every plant sub-step:
random bias + harmonic disturbances within the declared bounds, random starts with h(x0) > 0,
constant or braking leads (up to a_lead_max, to a standstill), latency 0 and 1."""

import math
import random

import pytest

import cosim

G, M, CD, TH = 9.81, 1650.0, 1.0, 1.8


def h0(barrier, v, z, v_l, a_lead, d_max=200.0, d_bias=100.0, d0=2.0):
    if barrier == 0:
        return z - TH * v - (v - v_l) ** 2 / (2 * CD * G)
    b_e = CD * G - G * (d_max + d_bias) / M
    return z - d0 - TH * v - v * v / (2 * b_e) + v_l * v_l / (2 * a_lead)


def scenario(rng, barrier, T, latency):
    a_lead = 9.0 if barrier == 1 else 3.0
    bias = rng.uniform(-100, 100) if barrier == 1 else 0.0
    v0, v_l0 = rng.uniform(0, 30), rng.uniform(0, 30)
    z0 = max(0.1, -h0(barrier, v0, 0.0, v_l0, a_lead) + rng.uniform(0.5, 30))
    s = {"barrier": barrier, "a_lead_max": a_lead, "latency_steps": latency,
         "exo_bias": 1 if barrier == 1 else 0,
         "dist_amp": rng.uniform(-200, 200), "dist_phase": rng.uniform(0, 2 * math.pi),
         "dist_bias": bias, "v0": v0, "v_l0": v_l0, "z0": z0}
    if rng.random() < 0.5:
        s.update({"lead_profile": 1, "brake_t0": rng.uniform(0, 4),
                  "brake_decel": rng.uniform(0.5, a_lead), "v_l_min": 0.0})
    return s


CELLS = [(b, T, L) for b in (1, 0) for T in (0.001, 0.01, 0.05, 0.1) for L in (0, 1)]


@pytest.mark.parametrize("barrier,T,latency", CELLS)
def test_in_class_runs_through_the_fmus_stay_safe(fmu_dir, barrier, T, latency):
    rng = random.Random(hash((barrier, T, latency)) & 0xFFFF)
    stop = 4.0 if T < 0.005 else 10.0
    for _ in range(3):
        s = scenario(rng, barrier, T, latency)
        rows, summary = cosim.run("dobscc-sampled", T, stop, s, fmu_dir=fmu_dir)
        assert summary["min_h"] >= 0.0, (s, summary)
        assert summary["e_bound_violations"] == 0, s
        assert min(r["z"] for r in rows) >= 0.0, s


def test_emergency_stop_from_30_through_the_fmus(fmu_dir):
    s = {"v0": 30.0, "v_l0": 30.0, "z0": 90.0, "v_d": 35.0, "lead_profile": 1, "brake_t0": 5.0,
         "brake_decel": 9.0, "v_l_min": 0.0}
    rows, summary = cosim.run("dobscc-sampled", 0.01, 25.0, s, fmu_dir=fmu_dir)
    assert summary["min_h"] >= 0.0, summary
    assert summary["certified"] and summary["qp_infeasible_steps"] == 0
    stopped = [r["z"] for r in rows if r["t"] > 12.0]
    assert min(stopped) >= 2.0 and summary["final_z"] < 3.0, summary


@pytest.mark.parametrize("T,latency", [(0.01, 0), (0.1, 1)])
def test_steps_of_any_length_through_the_fmus(fmu_dir, T, latency):
    """Communication steps from 1e-13 s to T_s mixed into a braking-lead run (the last step
    before a stop time, event iterations, a variable-step master): no FMU error, certified at
    every sample, h >= 0 at every plant sub-step."""
    rng = random.Random(5)
    steps = []
    while sum(steps) < 8.0:
        r = rng.random()
        steps.append(1e-13 if r < 0.1 else T * 10 ** rng.uniform(-11, 0) if r < 0.4 else T)
    s = {"latency_steps": latency, "lead_profile": 1, "brake_t0": 2.0, "brake_decel": 9.0,
         "v_l_min": 0.0, "dist_bias": 100.0, "dist_amp": 200.0}
    rows, summary = cosim.run("dobscc-sampled", T, 8.0, s, fmu_dir=fmu_dir, step_sizes=steps)
    assert len(rows) == len(steps)
    assert all(r["precondition_ok"] == 1 and r["qp_status"] == 0 for r in rows)
    assert summary["min_h"] >= 0.0, summary
