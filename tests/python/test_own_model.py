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
    T, t, peak = 0.05, 0.0, -1.0
    t_max = float(cm.vars["T_max"].start)
    for _ in range(1200):
        loop_step(cm, c, pm, p, t, T)
        peak = max(peak, p.getReal(pm.vr("T_peak"))[0])
        t += T
    final = p.getReal(pm.vr("T"))[0]
    assert peak <= t_max, peak
    assert t_max - final < 0.02 * (t_max - 293.15), final
    assert c.getInteger(cm.vr("precondition_ok"))[0] == 1
    assert not [m for m in log.messages if m[0] >= 1], log.messages[:3]
    assert outputs_of(pm) == ["T", "T_peak", "d"]
    for s in (c, p):
        s.terminate()
        s.freeInstance()
