"""The closed loop in masters nobody here wrote: libcosim, the fmucontainer master, fmpy's SSP
runner; their trajectories agree with the fmpy loop within what their coupling explains."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest
from fmpy.ssp.ssd import read_ssd
from fmpy.validation import validate_fmu

import masters
from conftest import ROOT


# Scale of each signal: v and z relative to themselves (at least 1), u relative to the force
# scale m g (u crosses zero, where the observer's differentiation of the measured speed turns
# 1e-14 m/s of master time-base noise into nanonewtons).
SCALE = {"v": 1.0, "z": 1.0, "u": 1650 * 9.81}


def same_trajectory(a, b, tol):
    for key in ("v", "z", "u"):
        # the last u of the fmpy loop is not read from the FMU (the run ends)
        x, y = a["trace"][key][:-1], b["trace"][key][:-1]
        assert len(x) == len(y)
        rel = np.max(np.abs(x - y) / np.maximum(np.abs(y), SCALE[key]))
        assert rel < tol, f"{a['master']} vs {b['master']}: {key} differs by {rel}"


@pytest.fixture(scope="module")
def fmpy_runs(fmu_dir):
    return {L: masters.run_fmpy(latency=L, fmu_dir=fmu_dir) for L in (0, 1)}


def test_libcosim_with_latency_one_is_safe_and_equals_the_fmpy_loop(fmu_dir, fmpy_runs):
    s = masters.run_libcosim(latency=1, fmu_dir=fmu_dir)
    assert len(s["trace"]["t"]) == 2000 and s["trace"]["t"][-1] == pytest.approx(20.0)
    assert s["min_h"] >= 0.0, s["min_h"]
    # Jacobi + latency_steps = 1 applies exactly what the fmpy loop applies with latency 1.
    same_trajectory(s, fmpy_runs[1], 1e-9)


def test_libcosim_without_latency_reports_the_one_step_delay(fmu_dir, fmpy_runs):
    """latency_steps = 0 under a Jacobi master: u arrives one step late and the margin does not
    account for it. At T = 0.01 s the margin's slack absorbs it; at T = 0.1 s it does not."""
    s = masters.run_libcosim(latency=0, fmu_dir=fmu_dir)
    coarse = masters.run_libcosim(T=0.1, latency=0, fmu_dir=fmu_dir)
    covered = masters.run_libcosim(T=0.1, latency=1, fmu_dir=fmu_dir)
    print("libcosim min h:", json.dumps({"T=0.01": s["min_h"], "T=0.1": coarse["min_h"], "T=0.1 latency 1": covered["min_h"]}))
    assert len(s["trace"]["t"]) == 2000
    # The delay changes the trajectory a little at T = 0.01 s (explained by one step of delay)...
    dv = np.abs(s["trace"]["v"] - fmpy_runs[0]["trace"]["v"])
    assert 0 < dv.max() < 0.25 and dv[-1] < 0.01, (dv.max(), dv[-1])
    # ...and breaks safety at T = 0.1 s unless latency_steps = 1 tells the margin about it.
    assert coarse["min_h"] < 0.0 <= covered["min_h"], (coarse["min_h"], covered["min_h"])


def test_container_fmu_validates_is_safe_and_equals_the_fmpy_loop(fmu_dir, fmpy_runs, tmp_path):
    path = masters.build_container(str(tmp_path / "AccClosedLoop.fmu"), latency=1, fmu_dir=fmu_dir)
    assert validate_fmu(path) == []
    s = masters.run_container(path, latency=1)
    assert s["min_h"] >= 0.0, s["min_h"]
    same_trajectory(s, fmpy_runs[1], 1e-9)


def test_ssp_validates_against_the_schema_and_runs(fmu_dir, fmpy_runs, tmp_path):
    path = masters.write_ssp(str(tmp_path / "AccClosedLoop.ssp"), latency=1, fmu_dir=fmu_dir)
    ssd = read_ssd(path, validate=True)  # SSP 1.0 XSD shipped with fmpy
    assert {c.name for c in ssd.system.elements} == {"vehicle", "controller"}
    assert len(ssd.system.connections) == 4
    # OMSimulator needs its annotation to import the system (weakly coupled, fixed-step master
    # at T_s) and a Jacobi master needs latency_steps = 1, which the SSD sets.
    import xml.etree.ElementTree as ET
    import zipfile
    with zipfile.ZipFile(path) as z:
        root = ET.fromstring(z.read("SystemStructure.ssd"))
    oms = "{https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd}"
    ssd_ns = "{http://ssp-standard.org/SSP1/SystemStructureDescription}"
    master = root.find(f"{ssd_ns}System/{ssd_ns}Annotations//{oms}FixedStepMaster")
    assert master is not None and float(master.get("stepSize")) == 0.01
    assert root.find(f"{ssd_ns}DefaultExperiment//{oms}SimulationInformation") is not None
    latency = [p for p in root.iter("{http://ssp-standard.org/SSP1/SystemStructureParameterValues}Parameter")
               if p.get("name") == "latency_steps"]
    assert latency and latency[0][0].get("value") == "1"
    s = masters.run_ssp(path, latency=1)
    assert s["min_h"] >= 0.0
    # fmpy's SSP runner steps the vehicle before the controller reads it: a coupling between
    # Jacobi and Gauss-Seidel, so agreement is to the effect of that ordering, not to 1e-9.
    assert abs(s["final_v"] - fmpy_runs[1]["final_v"]) < 0.01


def test_masters_table_script_runs(fmu_dir, tmp_path):
    r = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "masters.py"), "--out",
                        str(tmp_path)], capture_output=True, text=True, check=True)
    rows = [line for line in r.stdout.splitlines() if line.startswith("| ") and "master" not in line]
    assert len(rows) == 5
    assert "ERROR" not in r.stdout + r.stderr, "a successful run prints no error"
    for row in rows:
        cells = [c.strip() for c in row.strip("|").split("|")]
        assert float(cells[4]) >= 0.0, row  # min h between samples, every master
    assert os.path.exists(tmp_path / "AccClosedLoop.ssp") and os.path.exists(tmp_path / "AccClosedLoop.fmu")
