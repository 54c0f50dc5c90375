"""The newcomer's commands: fmpy's command line on each FMU as is, scripts/cosim.py errors (one
line naming the FMU, exit code 2), and one result schema shared with the native CLI."""

import csv
import json
import os
import subprocess
import sys

import pytest

from conftest import ROOT
from fmu_helpers import REGISTERED

COSIM = os.path.join(ROOT, "scripts", "cosim.py")


@pytest.mark.parametrize("name", REGISTERED)
def test_fmpy_simulate_command_line_runs_each_fmu_as_is(fmu_dir, name, tmp_path):
    out = tmp_path / "result.csv"
    fmpy_cli = os.path.join(os.path.dirname(sys.executable), "fmpy")
    r = subprocess.run([fmpy_cli, "simulate",
                        os.path.join(fmu_dir, name + ".fmu"), "--output-file", str(out)],
                       capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "ERROR" not in r.stdout + r.stderr
    with open(out) as f:
        rows = list(csv.DictReader(f))
    assert len(rows) > 100
    outputs = [k for k in rows[0] if k != "time"]
    assert outputs and all(abs(float(row[k])) < 1e6 for row in rows for k in outputs)


@pytest.mark.parametrize("args,needle", [
    (["--set", "m=-5"], "DobsccAcc fmi2SetReal: 'm' = -5 is outside its range [1, 1000000] kg"),
    (["--set", "mas=3"], "no FMU variable 'mas'; variables: v, z, v_l"),
    (["--stop", "0"], "must be > 0"),
    (["--set", "T_s=0.5", "--T", "0.01"], "conflicts with --T 0.01"),
    (["--set", "T_s=-1"], "T_s) = -1.0 s must be > 0"),
    (["--T", "0.5", "--stop", "1"], "not observable"),
    (["--T", "0.02", "--stop", "1", "--set", "ctrl.T_s=0.02", "--set", "veh.max_substep=0"],
     "AccVehicle fmi2SetReal: 'max_substep' = 0 is outside its range"),
])
def test_cosim_errors_are_one_line_with_exit_code_2(fmu_dir, args, needle):
    r = subprocess.run([sys.executable, COSIM, "--fmu-dir", fmu_dir, *args],
                       capture_output=True, text=True)
    assert r.returncode == 2, (args, r.stdout, r.stderr)
    assert r.stdout == ""
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], (args, r.stderr)


def test_cosim_finds_the_venv_from_any_python(fmu_dir):
    """`python3 scripts/cosim.py` with a python that lacks fmpy re-runs itself in .venv."""
    bare = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else None
    if bare is None or subprocess.run([bare, "-c", "import fmpy"], capture_output=True).returncode == 0:
        pytest.skip("no python without fmpy on this machine")
    r = subprocess.run([bare, COSIM, "--fmu-dir", fmu_dir, "--stop", "0.1"], capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["t_end"] == 0.1


def test_native_and_fmu_results_share_one_schema(fmu_dir, dobscc_cli, tmp_path):
    import cosim
    native_csv, fmu_csv = tmp_path / "native.csv", tmp_path / "fmu.csv"
    r = subprocess.run([dobscc_cli, "simulate", "--t-end", "3", "--json", "--csv", str(native_csv)],
                       capture_output=True, text=True, check=True)
    native = json.loads(r.stdout)
    rows, s = cosim.run("dobscc-sampled", 0.01, 3.0, fmu_dir=fmu_dir)
    cosim.write_csv(rows, str(fmu_csv))
    with open(native_csv) as a, open(fmu_csv) as b:
        ha, hb = a.readline(), b.readline()
    assert ha == hb, (ha, hb)
    for key in ("mode", "T_s", "t_end", "t_min_h", "qp_infeasible_steps", "certified",
                "e_bound_violations"):
        assert native[key] == s[key], key
    for key in ("min_h", "final_v", "final_z", "u_min", "u_max", "h0", "he0"):
        assert native[key] == pytest.approx(s[key], rel=1e-9, abs=1e-9), key


def test_cosim_runs_the_servo_pair_with_columns_from_the_model_descriptions(fmu_dir, dobscc_cli, tmp_path):
    out = tmp_path / "servo.csv"
    r = subprocess.run([sys.executable, COSIM, "--fmu-dir", fmu_dir, "--model", "servo", "--stop", "2",
                        "--csv", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    fmu = json.loads(r.stdout)
    native = json.loads(subprocess.run([dobscc_cli, "simulate", "--model", "servo", "--t-end", "2", "--json"],
                                       check=True, capture_output=True, text=True).stdout)
    assert fmu["certified"] and native["certified"]
    for key in ("theta", "theta_dot", "theta_peak"):
        assert abs(fmu["final"][key] - native["final"][key]) < 1e-12, key
        assert abs(fmu["max"][key] - native["max"][key]) < 1e-12, key
    with open(out) as f:
        header = next(csv.reader(f))
    assert header[:6] == ["t", "theta", "theta_dot", "theta_peak", "d", "h_min"]
    assert header[6:9] == ["u", "u_bar", "d_hat"] and "precondition_ok" in header
    # The lowest h between samples is the plant's, at its sub-steps: at most h at the samples.
    assert 0.0 <= fmu["min_h"] <= fmu["min_h_at_samples"], fmu
