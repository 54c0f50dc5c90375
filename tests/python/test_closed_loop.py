"""The ACC closed loop through both FMUs in an fmpy master loop (scripts/cosim.py)."""

import csv
import json
import os
import subprocess
import sys
import tempfile

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

import cosim
from conftest import ROOT

U_MAX = 1650 * 9.81
U_MIN = -1650 * 9.81


@pytest.fixture(scope="module")
def paper(fmu_dir):
    return {mode: cosim.run(mode, 0.01, 20.0, cosim.PAPER, fmu_dir=fmu_dir)
            for mode in ("scc", "dobscc-sampled")}


def test_scc_leaves_the_safe_set(paper):
    rows, s = paper["scc"]
    assert s["min_h"] < 0.0, "SCC should violate safety under the paper's disturbance (Fig. 3)"
    assert s["t_min_h"] > 6.0


def test_sampled_dobscc_is_safe_at_every_step_and_tracks_the_leader(paper):
    rows, s = paper["dobscc-sampled"]
    assert all(r["h_min"] >= 0.0 for r in rows), min(r["h_min"] for r in rows)
    assert abs(s["final_v"] - 14.0) < 0.1
    assert s["certified"] and s["qp_infeasible_steps"] == 0 and s["e_bound_violations"] == 0
    assert all(U_MIN - 1e-9 <= r["u"] <= U_MAX + 1e-9 for r in rows)
    assert all(np.isfinite([r["u"], r["phi"], r["d_hat"]]).all() for r in rows)


@pytest.mark.parametrize("T", [0.05, 0.1])
def test_sampled_dobscc_is_safe_at_coarse_sampling(fmu_dir, T):
    rows, s = cosim.run("dobscc-sampled", T, 20.0, fmu_dir=fmu_dir)
    assert s["min_h"] >= 0.0, s
    assert all(U_MIN - 1e-9 <= r["u"] <= U_MAX + 1e-9 for r in rows)


def test_continuous_constraint_at_coarse_sampling_is_unsafe(fmu_dir, tmp_path):
    """Mode 1 (the paper's continuous constraint, no margin) held at T = 0.1 s."""
    rows, s = cosim.run("dobscc", 0.1, 20.0, cosim.PAPER, fmu_dir=fmu_dir)
    with open(tmp_path / "continuous_T0.1.json", "w") as f:
        json.dump(s, f, indent=2)
    assert len(rows) == 200 and np.isfinite(s["min_h"])
    # Without the margin the continuous constraint is not safe between samples at T = 0.1 s.
    assert s["min_h"] < 0.0, s


def test_simulate_fmu_runs_the_vehicle_alone(fmu_dir):
    r = simulate_fmu(os.path.join(fmu_dir, "AccVehicle.fmu"))
    assert r["time"][-1] == pytest.approx(20.0)
    assert np.isfinite(r["v"]).all()


def test_simulate_fmu_runs_the_controller_with_an_input_table(fmu_dir):
    path = os.path.join(fmu_dir, "DobsccAcc.fmu")
    md = read_model_description(path)
    t = np.linspace(0.0, 20.0, 201)
    table = np.array(list(zip(t, 20.0 - 0.3 * t, 100.0 - 3.0 * t, np.full_like(t, 14.0))),
                     dtype=[("time", float), ("v", float), ("z", float), ("v_l", float)])
    # fmpy doubles the output interval above 1000 points, so the DefaultExperiment's step
    # (= T_s) is passed explicitly: a longer step is refused by design.
    r = simulate_fmu(path, input=table, output_interval=float(md.defaultExperiment.stepSize),
                     stop_time=20.0, output=["u", "h", "qp_status"])
    assert len(r) == 2001
    assert np.isfinite(r["u"]).all()
    assert (r["u"] >= U_MIN - 1e-9).all() and (r["u"] <= U_MAX + 1e-9).all()


def native_rows(cli, args):
    path = os.path.join(ROOT, "target", f"native-{os.getpid()}.csv")
    subprocess.run([cli, "simulate", *args, "--csv", path], check=True, stdout=subprocess.DEVNULL)
    with open(path) as f:
        rows = list(csv.DictReader(f))
    os.remove(path)
    return rows


@pytest.mark.parametrize("mode", ["scc", "dobscc", "dobscc-sampled"])
def test_fmu_closed_loop_matches_the_native_simulator(fmu_dir, dobscc_cli, mode):
    rows, _ = cosim.run(mode, 0.01, 20.0, fmu_dir=fmu_dir)
    native = native_rows(dobscc_cli, ["--mode", mode])
    assert len(native) == len(rows)
    for key in ("u", "v", "z"):
        a = np.array([r[key] for r in rows])
        b = np.array([float(r[key]) for r in native])
        rel = np.max(np.abs(a - b) / np.maximum(np.abs(b), 1.0))
        assert rel < 1e-9, f"{mode}: {key} differs by {rel}"


def test_fmu_controller_reproduces_native_u_from_recorded_inputs(fmu_dir, dobscc_cli):
    """Drive DobsccAcc alone with the native run's inputs: same controller, same u."""
    from fmu_helpers import Model, start
    native = native_rows(dobscc_cli, ["--mode", "dobscc-sampled"])
    m = Model(os.path.join(fmu_dir, "DobsccAcc.fmu"))
    s = start(m)
    vin, vu = m.vr("v", "z", "v_l"), m.vr("u")
    worst, t = 0.0, 0.0
    for r in native:
        assert abs(float(r["t"]) - t) < 1e-9, "native and FMU clocks advance alike (t + T)"
        s.setReal(vin, [float(r["v"]), float(r["z"]), float(r["v_l"])])
        u = s.getReal(vu)[0]
        worst = max(worst, abs(u - float(r["u"])) / max(abs(float(r["u"])), 1.0))
        s.doStep(t, 0.01)
        t += 0.01
    s.terminate()
    s.freeInstance()
    m.close()
    assert worst <= 1e-12, worst


def test_overrides_reproduce_the_demo_configuration(fmu_dir):
    rows, s = cosim.run("scc", 0.02, 20.0, {**cosim.PAPER, "c_a": 0.3, "c_d": 0.3, "dist_amp": 0.0},
                        fmu_dir=fmu_dir)
    assert s["final_v"] == pytest.approx(14.015, abs=2e-3)
    assert s["final_z"] == pytest.approx(25.23, abs=1e-2)
    assert s["u_min"] == pytest.approx(-2627.5, abs=1.0)
    assert all(r["u"] == pytest.approx(4855.95, abs=1e-6) for r in rows if r["t"] < 0.2 - 1e-9)
    assert s["min_h"] >= 0.0


def test_unknown_override_is_refused(fmu_dir):
    with pytest.raises(KeyError):
        cosim.run("scc", 0.01, 1.0, {"no_such": 1.0}, fmu_dir=fmu_dir)


FMPY = os.path.join(os.path.dirname(sys.executable), "fmpy")
ALL_FMUS = ["DobsccAcc", "AccVehicle", "DobsccServo", "ServoPlant", "ThermalController",
            "ThermalPlant"]


@pytest.fixture(scope="module")
def every_fmu(fmu_dir, thermal_fmus):
    return fmu_dir


def fmpy_cli(fmu_dir, name, *args):
    return subprocess.run([FMPY, "simulate", os.path.join(fmu_dir, f"{name}.fmu"), *args],
                          capture_output=True, text=True, cwd=tempfile.gettempdir())


@pytest.mark.parametrize("name", ALL_FMUS)
def test_fmpy_one_liner_runs_every_fmu_at_its_default_experiment(every_fmu, name):
    r = fmpy_cli(every_fmu, name)
    assert r.returncode == 0, r.stdout + r.stderr


@pytest.mark.parametrize("name", ["DobsccAcc", "DobsccServo", "ThermalController"])
def test_fmpy_one_liner_with_a_long_stop_time_says_which_output_interval(every_fmu, name):
    fmu_dir = every_fmu
    md = read_model_description(os.path.join(fmu_dir, f"{name}.fmu"))
    t_s = float(md.defaultExperiment.stepSize)
    stop = str(3000 * t_s)  # fmpy coarsens the grid above 1000 points
    r = fmpy_cli(fmu_dir, name, "--stop-time", stop)
    assert r.returncode != 0
    lines = [x for x in (r.stdout + r.stderr).splitlines() if "exceeds T_s" in x]
    assert len(lines) == 1 and f"--output-interval {t_s:g}" in lines[0], r.stdout + r.stderr
    ok = fmpy_cli(fmu_dir, name, "--stop-time", stop, "--output-interval", f"{t_s:g}")
    assert ok.returncode == 0, ok.stdout + ok.stderr


@pytest.mark.parametrize("name", ["AccVehicle", "ServoPlant", "ThermalPlant"])
def test_fmpy_one_liner_runs_every_plant_at_any_stop_time(every_fmu, name):
    r = fmpy_cli(every_fmu, name, "--stop-time", "60")
    assert r.returncode == 0, r.stdout + r.stderr
