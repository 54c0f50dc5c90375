"""The ACC through a powertrain (DobsccAccLag with AccVehicleLag) in fmpy: an emergency stop
with a 0.2 s dead time and a 0.3 s lag is certified at every sample and safe at every plant
sub-step, equal to the native closed loop; bad configurations and measurements are refused
with a message naming what is wrong."""

import json
import os
import subprocess
import sys

from conftest import ROOT
from fmu_helpers import Log, Model, fails, fmu_path, start

sys.path.insert(0, os.path.join(ROOT, "scripts"))
import cosim  # noqa: E402

STOP = {"v0": 30, "v_l0": 30, "z0": 100, "lead_profile": 1, "brake_t0": 5, "brake_decel": 9,
        "ctrl.v_d": 35, "input_delay": 0.2, "tau_act": 0.3}


def test_an_emergency_stop_with_dead_time_through_the_fmus_equals_the_native_loop(fmu_dir,
                                                                                  dobscc_cli):
    cols, rows, s = cosim.run_pair("acc_lag", stop=25.0, overrides=STOP, fmu_dir=fmu_dir)
    assert s["certified"] and s["qp_infeasible_steps"] == 0
    assert s["min"]["h_min"] >= 0.0, s["min"]
    # Both stopped, at least d_standstill apart.
    assert s["final"]["v"] <= 0.1 and s["final"]["z"] >= 2.0
    assert all(r["h_cert"] >= 0.0 for r in rows)
    args = [dobscc_cli, "simulate", "--model", "acc_lag", "--t-end", "25", "--json"]
    for k, v in STOP.items():
        args += ["--set", f"{k}={v}"]
    native = json.loads(subprocess.run(args, capture_output=True, text=True, check=True).stdout)
    assert native["certified"]
    for key in ("h_min", "z", "v", "F"):
        assert abs(native["min"][key] - s["min"][key]) <= 1e-9 * (1 + abs(s["min"][key])), key
        assert abs(native["final"][key] - s["final"][key]) <= 1e-9 * (1 + abs(s["final"][key])), key


def test_a_dead_time_of_no_whole_number_of_samples_is_refused_at_initialization(fmu_dir):
    m = Model(fmu_path(fmu_dir, "DobsccAccLag"))
    log = Log()
    s = m.slave("bad")
    s.instantiate(callbacks=log.callbacks, loggingOn=True)
    s.setReal(m.vr("input_delay"), [0.015])
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    assert fails(s.exitInitializationMode) and "input_delay" in log.text(), log.text()
    s.freeInstance()
    m.close()


def test_a_period_whose_window_passes_the_design_speed_is_refused_at_initialization(fmu_dir):
    # Full braking keeps the certificate's set up to 50 m/s: a period over which a window from
    # v_d (24 m/s) may pass it is refused naming T_s; 0.2 s is accepted and runs certified.
    m = Model(fmu_path(fmu_dir, "DobsccAccLag"))
    for t_s, refused in ((2.0, True), (0.2, False)):
        log = Log()
        s = m.slave(f"T_s {t_s}")
        s.instantiate(callbacks=log.callbacks, loggingOn=True)
        s.setReal(m.vr("T_s"), [t_s])
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        if refused:
            assert fails(s.exitInitializationMode), t_s
            assert f"T_s = {t_s:g} s with input_delay" in log.text(), log.text()
            assert "50 m/s" in log.text(), log.text()
        else:
            s.exitInitializationMode()
            # 20 m/s, 100 m behind a 14 m/s lead, the force holding the speed.
            for name, value in (("v", 20.0), ("z", 100.0), ("v_l", 14.0), ("F", 500.0)):
                s.setReal(m.vr(name), [value])
            s.doStep(0.0, t_s)
            assert s.getInteger(m.vr("precondition_ok"))[0] == 1, log.text()
        s.freeInstance()
    m.close()


def test_a_measured_force_beyond_the_saturation_is_refused(fmu_dir):
    m = Model(fmu_path(fmu_dir, "DobsccAccLag"))
    log = Log()
    s = start(m, log)
    s.setReal(m.vr("F"), [5e4])
    assert fails(s.doStep, 0.0, 0.01) and "saturation" in log.text(), log.text()
    s.freeInstance()
    m.close()
