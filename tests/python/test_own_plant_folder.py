"""A plant of the user's own, run as a new user runs it: its FMUs packaged into a folder of
their own (`scripts/build-fmu --package ... --out DIR`, or `--manifest-path` for a crate outside
this workspace), then `scripts/cosim.py --fmu-dir DIR --pair CONTROLLER,PLANT` (model names from
the model descriptions), FMI 2.0 and 3.0. The example is examples/battery: a self-heating battery
pack (exp(-E/T)), a bounded-rate ambient, a time constant of half an hour and T_s = 1 s."""

import json
import os
import shutil
import subprocess
import sys

import pytest

from conftest import ROOT

COSIM = os.path.join(ROOT, "scripts", "cosim.py")
PAIR = "BatteryController,BatteryPack"


def cosim(*args):
    r = subprocess.run([sys.executable, COSIM, *args], capture_output=True, text=True, cwd=ROOT)
    return r.returncode, r.stdout, r.stderr


@pytest.mark.parametrize("fmi", ["2", "3"])
def test_the_pair_runs_from_its_own_folder_certified_and_safe_between_samples(battery_fmus, fmi):
    code, out, err = cosim("--fmi", fmi, "--fmu-dir", battery_fmus[fmi], "--pair", PAIR,
                           "--set", "plant.T0=305", "--set", "dist_bias=2")
    assert code == 0, err
    s = json.loads(out)
    # The controller's default experiment: 1,000 s at T_s = 1 s.
    assert s["samples"] == 1000 and s["T_s"] == 1.0, s
    assert s["certified"] and s["qp_infeasible_steps"] == 0, s
    # Between samples: the plant's lowest h over each step at its sub-steps.
    assert 0.0 <= s["min_h"] <= s["min_h_at_samples"], s
    assert s["max"]["T_peak"] <= 318.15, s
    assert 318.15 - s["final"]["T"] < 1.0, s


def test_fmi2_and_fmi3_pairs_agree(battery_fmus):
    runs = []
    for fmi in ("2", "3"):
        code, out, err = cosim("--fmi", fmi, "--fmu-dir", battery_fmus[fmi], "--pair", PAIR,
                               "--stop", "200")
        assert code == 0, err
        runs.append(json.loads(out))
    assert runs[0]["final"] == runs[1]["final"] and runs[0]["min_h"] == runs[1]["min_h"]


def test_a_period_whose_holds_do_not_close_is_refused_at_initialization_naming_t_s(battery_fmus):
    code, out, err = cosim("--fmu-dir", battery_fmus["2"], "--pair", PAIR, "--T", "8",
                           "--stop", "80", "--set", "ctrl.q0=7.8e12", "--set", "ctrl.u_max=1e6")
    assert code == 2, out
    assert "T_s = 8 s" in err and "the longest period whose holds close is" in err, err
    advised = float(err.split("the longest period whose holds close is ")[1].split(" ")[0])
    code, out, err = cosim("--fmu-dir", battery_fmus["2"], "--pair", PAIR, "--T", str(advised),
                           "--stop", str(50 * advised), "--set", "ctrl.q0=7.8e12",
                           "--set", "ctrl.u_max=1e6", "--set", "plant.q0=7.8e12",
                           "--set", "plant.T0=300")
    assert code == 0, err
    assert json.loads(out)["certified"], out


def test_an_unknown_pair_names_what_the_folder_holds(battery_fmus, tmp_path):
    code, _, err = cosim("--fmu-dir", str(tmp_path), "--pair", PAIR)
    assert code == 2 and "does not exist" in err, err
    code, _, err = cosim("--pair", "OnlyOne")
    assert code == 2 and "--pair expects CONTROLLER,PLANT" in err, err


def test_a_crate_outside_the_workspace_is_built_and_packaged_with_manifest_path(tmp_path):
    """The battery crate copied outside the repository as a crate of its own (renamed, its
    path dependencies pointed back, the workspace's lock file), built and packaged with
    --manifest-path, and run from the folder it was packaged into. It shares this workspace's
    target directory (CARGO_TARGET_DIR) only so as not to compile dobscc twice."""
    crate = tmp_path / "pack"
    shutil.copytree(os.path.join(ROOT, "examples", "battery"), crate,
                    ignore=shutil.ignore_patterns("target"))
    shutil.copy(os.path.join(ROOT, "Cargo.lock"), crate / "Cargo.lock")
    manifest = (crate / "Cargo.toml").read_text()
    for key in ("edition", "version", "license", "rust-version"):
        manifest = manifest.replace(f"{key}.workspace = true\n", "")
    manifest = manifest.replace('name = "battery-pack"',
                                'name = "pack-outside"\nedition = "2024"\nversion = "0.1.0"')
    manifest = manifest.replace('path = "../..', f'path = "{ROOT}')
    (crate / "Cargo.toml").write_text(manifest + "\n[workspace]\n")
    bins = crate / "src" / "bin"
    for fmi in ("", "3"):
        text = (bins / f"battery-fmu{fmi}-files.rs").read_text().replace("battery_pack::",
                                                                          "pack_outside::")
        (bins / f"outside-fmu{fmi}-files.rs").write_text(text)
        (bins / f"battery-fmu{fmi}-files.rs").unlink()
    out = tmp_path / "fmus"
    env = {**os.environ, "CARGO_TARGET_DIR": os.path.join(ROOT, "target")}
    r = subprocess.run([os.path.join(ROOT, "scripts", "build-fmu"), "--manifest-path",
                        str(crate / "Cargo.toml"), "--files-bin", "outside-fmu-files",
                        "--fmi3-files-bin", "outside-fmu3-files", "--out", str(out)],
                       capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr
    for folder, fmi in ((out, "2"), (tmp_path / "fmus3", "3")):
        assert sorted(os.listdir(folder)) == ["BatteryController.fmu", "BatteryPack.fmu"]
        code, stdout, err = cosim("--fmi", fmi, "--fmu-dir", str(folder), "--pair", PAIR,
                                  "--stop", "50")
        assert code == 0, err
        assert json.loads(stdout)["certified"]


def test_a_safety_map_of_the_pair_runs_through_its_fmus(battery_fmus, tmp_path):
    spec = {"modes": ["dobscc-sampled"], "t_end": 100.0, "chunk": 2,
            "x": "ctrl.T_s", "y": "plant.dist_bias", "h_unit": "K",
            "fixed": {"plant.T0": 315.0},
            "grid": {"ctrl.T_s": [1.0, 2.0], "plant.dist_bias": [0.0, 2.0]}}
    path = tmp_path / "battery.json"
    path.write_text(json.dumps(spec))
    out = tmp_path / "map"
    r = subprocess.run([os.path.join(ROOT, "scripts", "safety-map"), "--spec", str(path),
                        "--pair", PAIR, "--fmu-dir", battery_fmus["2"], "--out", str(out),
                        "--workers", "1"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    import csv
    with open(out / "results.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 4 and all(row["status"] == "ok" for row in rows), rows
    assert all(row["certified"] == "1" and float(row["min_h"]) >= 0.0 for row in rows), rows
    assert (out / "heatmap_min_h.png").exists()
    assert not (out / "heatmap_conservativeness.png").exists()
