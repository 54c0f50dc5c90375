"""The worked third model of docs/own-model.md (examples/thermal, a crate outside src/ that
uses dobscc's public API only) packaged as FMUs: they pass fmpy's validation, the FMI 2.0 XSD
and fmutool, and their closed loop in fmpy keeps T <= T_max at every plant sub-step."""

import os
import subprocess
import sys
import zipfile

import fmpy
import pytest
from fmpy.validation import validate_fmu
from lxml import etree

from conftest import ROOT
from fmu_helpers import Log, Model, loop_step, outputs_of, start


@pytest.mark.parametrize("name", ["ThermalController", "ThermalPlant"])
def test_the_users_fmus_validate(thermal_fmus, name):
    assert validate_fmu(thermal_fmus[name]) == []
    xsd = os.path.join(os.path.dirname(fmpy.__file__), "schema", "fmi2", "fmi2ModelDescription.xsd")
    schema = etree.XMLSchema(file=xsd)
    with zipfile.ZipFile(thermal_fmus[name]) as z:
        assert schema.validate(etree.fromstring(z.read("modelDescription.xml"))), schema.error_log
    exe = os.path.join(os.path.dirname(sys.executable), "fmutool")
    r = subprocess.run([exe, "-input", thermal_fmus[name], "-check"], capture_output=True, text=True)
    assert r.returncode == 0 and "ERROR" not in r.stdout + r.stderr, r.stdout + r.stderr


def test_the_users_closed_loop_keeps_the_limit(thermal_fmus):
    cm, pm = Model(thermal_fmus["ThermalController"]), Model(thermal_fmus["ThermalPlant"])
    log = Log()
    c, p = start(cm, log), start(pm)
    T, t, peak, h_min = 0.05, 0.0, -1.0, float("inf")
    t_max = float(cm.vars["T_max"].start)
    for _ in range(1200):
        loop_step(cm, c, pm, p, t, T)
        peak = max(peak, p.getReal(pm.vr("T_peak"))[0])
        h_min = min(h_min, p.getReal(pm.vr("h_min"))[0])
        t += T
    final = p.getReal(pm.vr("T"))[0]
    assert peak <= t_max, peak
    # The plant's own h between samples agrees with its peak: h = T_max - T.
    assert abs(h_min - (t_max - peak)) <= 1e-9, (h_min, peak)
    assert t_max - final < 0.02 * (t_max - 293.15), final
    assert c.getInteger(cm.vr("precondition_ok"))[0] == 1
    assert not [m for m in log.messages if m[0] >= 1], log.messages[:3]
    assert outputs_of(pm) == ["T", "T_peak", "d", "h_min"]
    for s in (c, p):
        s.terminate()
        s.freeInstance()


# The fourth plant, the DC motor of docs/own-model.md, registered by one line: its FMUs are
# built with the others and run through the registry-driven fmpy loop and fmpy simulate.
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import cosim  # noqa: E402


def test_the_guides_motor_runs_through_its_fmus_and_keeps_its_limit(fmu_dir):
    assert "dc_motor" in cosim.pairs()
    columns, rows, summary = cosim.run_pair("dc_motor", fmu_dir=fmu_dir)
    assert summary["certified"] and summary["qp_infeasible_steps"] == 0, summary
    assert summary["max"]["w_peak"] <= 300.0, summary
    assert summary["final"]["w"] > 295.0, summary
    assert columns[:5] == ["t", "w", "w_peak", "d", "h_min"], columns
    assert summary["min_h"] >= 0.0, summary
    _, _, scc = cosim.run_pair("dc_motor", mode="scc", fmu_dir=fmu_dir)
    assert scc["max"]["w_peak"] > 300.0, scc


@pytest.mark.parametrize("name", ["DobsccDcMotor", "DcMotorPlant"])
def test_the_guides_motor_fmus_simulate_alone(fmu_dir, name):
    r = fmpy.simulate_fmu(os.path.join(fmu_dir, name + ".fmu"))
    assert len(r) > 100


@pytest.mark.parametrize("name", ["ThermalController", "ThermalPlant"])
def test_the_users_fmi3_fmus_validate_and_simulate(thermal_fmus, name):
    path = os.path.join(ROOT, "target", "fmu3", name + ".fmu")
    assert validate_fmu(path) == []
    r = fmpy.simulate_fmu(path, stop_time=5.0, output_interval=0.05, use_event_mode=True,
                          early_return_allowed=True)
    assert r["time"][-1] == pytest.approx(5.0)


def test_the_users_fmi3_closed_loop_in_event_mode_equals_its_fmi2_loop(thermal_fmus):
    from test_fmi3 import Fmu3
    fmu3 = os.path.join(ROOT, "target", "fmu3")
    c = Fmu3(os.path.join(fmu3, "ThermalController.fmu"), event_mode=True)
    p = Fmu3(os.path.join(fmu3, "ThermalPlant.fmu"))
    cm, pm = Model(thermal_fmus["ThermalController"]), Model(thermal_fmus["ThermalPlant"])
    c2, p2 = start(cm), start(pm)
    try:
        c.init()
        p.init()
        inputs = [v.name for v in c.md.modelVariables if v.causality == "input"]
        T, t = 0.05, 0.0
        for _ in range(400):
            c.s.setFloat64(c.vr(*inputs), p.s.getFloat64(p.vr(*inputs)))
            c.s.updateDiscreteStates()
            u = c.s.getFloat64(c.vr("u"))[0]
            p.s.setFloat64(p.vr("u"), [u])
            c.s.enterStepMode()
            c.s.doStep(t, T)
            p.s.doStep(t, T)
            c.s.enterEventMode()
            loop_step(cm, c2, pm, p2, t, T)
            t += T
            assert abs(p.s.getFloat64(p.vr("T"))[0] - p2.getReal(pm.vr("T"))[0]) <= 1e-9
        assert p.s.getFloat64(p.vr("T_peak"))[0] <= float(cm.vars["T_max"].start)
    finally:
        c.close()
        p.close()
        for s in (c2, p2):
            s.terminate()
            s.freeInstance()
