"""Safety maps on Dask: the smoke preset on a LocalCluster with 2 workers, natively and through
the FMUs (the cross-check), and a rerun that skips finished chunks. Asserts files and contents,
never a time."""

import csv
import os
import subprocess
import sys

import pytest

from conftest import ROOT

SCRIPT = os.path.join(ROOT, "scripts", "safety_map.py")


def run_map(out, *extra):
    r = subprocess.run([sys.executable, SCRIPT, "--preset", "smoke", "--out", str(out),
                        "--workers", "2", *extra], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    return r


@pytest.fixture(scope="module")
def native_map(dobscc_cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("map")
    run_map(out, "--binary", dobscc_cli)
    with open(out / "results.csv") as f:
        return out, list(csv.DictReader(f))


def test_smoke_map_writes_results_maps_and_summary(native_map, dobscc_cli):
    out, rows = native_map
    assert len(rows) == 240 and all(r["status"] == "ok" for r in rows)
    assert [int(r["id"]) for r in rows] == list(range(240))
    for png in ("heatmap_min_h.png", "heatmap_conservativeness.png"):
        assert os.path.getsize(out / png) > 10_000
    unsafe = {m: sum(float(r["min_h"]) < 0 for r in rows if r["mode"] == m)
              for m in ("scc", "dobscc", "dobscc-sampled")}
    assert unsafe["scc"] > 0 and unsafe["dobscc-sampled"] == 0, unsafe
    summary = (out / "summary.md").read_text()
    assert f"| scc | 80 | 0 | 0 | {unsafe['scc']} |" in summary, summary
    assert "| dobscc-sampled | 80 | 0 | 0 | 0 | 0 | 0 |" in summary, summary
    rerun = run_map(out, "--binary", dobscc_cli)
    assert "6 already done" in rerun.stderr


def test_fmu_engine_agrees_with_the_native_engine(native_map, fmu_dir, tmp_path):
    _, native = native_map
    run_map(tmp_path, "--engine", "fmu", "--fmu-dir", fmu_dir)
    with open(tmp_path / "results.csv") as f:
        fmu = {r["id"]: r for r in csv.DictReader(f)}
    for r in native:
        a, b = float(r["min_h"]), float(fmu[r["id"]]["min_h"])
        assert abs(a - b) <= 1e-6 * max(1.0, abs(a)), (r, fmu[r["id"]])
        assert r["qp_infeasible_steps"] == fmu[r["id"]]["qp_infeasible_steps"]


@pytest.mark.parametrize("preset,figure", [("paper", "map_paper_min_h.png"),
                                           ("paper-start", "map_paper_start_min_h.png")])
def test_readme_safety_maps_equal_a_fresh_run(dobscc_cli, tmp_path, preset, figure):
    r = subprocess.run([sys.executable, SCRIPT, "--preset", preset, "--out", str(tmp_path),
                        "--workers", "2", "--binary", dobscc_cli], capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stderr
    import filecmp
    shipped = os.path.join(ROOT, "docs", "figures", figure)
    assert filecmp.cmp(tmp_path / "heatmap_min_h.png", shipped, shallow=False), figure
    assert filecmp.cmp(tmp_path / "heatmap_min_h.svg", shipped.replace(".png", ".svg"),
                       shallow=False), figure.replace(".png", ".svg")
    # Inside the declared class (h(x0) >= 0) the sampled-data controller never leaves the safe set.
    with open(tmp_path / "results.csv") as f:
        rows = list(csv.DictReader(f))
    assert not [r for r in rows if r["mode"] == "dobscc-sampled" and float(r["h0"]) >= 0
                and float(r["min_h"]) < 0]
    assert any(float(r["min_h"]) < 0 for r in rows if r["mode"] == "scc")


def test_map_axes_are_labelled_with_the_parameters_owner_and_unit(dobscc_cli):
    sys.path.insert(0, os.path.dirname(SCRIPT))
    import safety_map
    units = safety_map.parameter_units(dobscc_cli)
    assert safety_map.axis_label("ctrl.T_s", units) == "T_s, controller (s)"
    assert safety_map.axis_label("veh.dist_amp", units) == "dist_amp, vehicle (kg)"
    assert safety_map.axis_label("veh.v0", units) == "v0, vehicle (m/s)"
    assert safety_map.pretty_unit("N.s2/m2") == "N·s²/m²"
    assert safety_map.pretty_unit("1") == "1"


def test_safety_map_without_out_writes_out_safety_map(dobscc_cli, tmp_path):
    import json
    spec = {"modes": ["dobscc-sampled"], "t_end": 0.5, "chunk": 2, "x": "ctrl.T_s",
            "y": "veh.dist_amp", "grid": {"ctrl.T_s": [0.01, 0.02], "veh.dist_amp": [0, 50]}}
    (tmp_path / "spec.json").write_text(json.dumps(spec))
    r = subprocess.run([sys.executable, SCRIPT, "--spec", "spec.json", "--workers", "1",
                        "--binary", dobscc_cli], capture_output=True, text=True, timeout=600,
                       cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "out" / "safety-map" / "results.csv").exists()
    assert (tmp_path / "out" / "safety-map" / "heatmap_min_h.svg").exists()


def test_a_map_of_another_registered_model(dobscc_cli, tmp_path):
    """The DC motor (registered by one line) through the same map, its axes labelled from its
    own parameter table; only the ACC has the conservativeness map."""
    r = subprocess.run([sys.executable, SCRIPT, "--preset", "dc-motor", "--out", str(tmp_path),
                        "--workers", "2", "--binary", dobscc_cli], capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stderr
    with open(tmp_path / "results.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 27 and all(r["status"] == "ok" and r["model"] == "dc_motor" for r in rows)
    sampled = [r for r in rows if r["mode"] == "dobscc-sampled"]
    assert all(float(r["h0"]) >= 0 and float(r["min_h"]) >= 0 and r["certified"] == "1"
               for r in sampled), sampled
    assert any(float(r["min_h"]) < 0 for r in rows if r["mode"] == "scc")
    assert (tmp_path / "heatmap_min_h.png").exists()
    assert not (tmp_path / "heatmap_conservativeness.png").exists()
    assert "(rad/s) |" in (tmp_path / "summary.md").read_text()
    sys.path.insert(0, os.path.dirname(SCRIPT))
    import safety_map
    units = safety_map.parameter_units(dobscc_cli, "dc_motor")
    assert safety_map.axis_label("plant.dist_amp", units) == "dist_amp, plant (N·m)"


def test_the_powertrain_preset_at_a_smaller_size_has_no_unsafe_and_no_uncertified_run(
        dobscc_cli, tmp_path):
    """The acc-lag preset (2,000 seeded in-class runs) with another seed and 60 runs: every run
    certified at every sample, h >= 0 between samples."""
    import json
    sys.path.insert(0, os.path.dirname(SCRIPT))
    import safety_map
    spec = json.loads(json.dumps(safety_map.PRESETS["acc-lag"]))
    spec["sample"].update({"n": 60, "seed": 7})
    spec["chunk"] = 30
    path = tmp_path / "spec.json"
    path.write_text(json.dumps(spec))
    r = subprocess.run([sys.executable, SCRIPT, "--spec", str(path), "--out", str(tmp_path / "map"),
                        "--workers", "2", "--binary", dobscc_cli], capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stderr
    with open(tmp_path / "map" / "results.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 60 and all(r["status"] == "ok" for r in rows), rows[:2]
    assert {r["input_delay"] for r in rows} == {"0.0", "0.1", "0.2"}
    bad = [r for r in rows if not (float(r["min_h"]) >= 0 and r["certified"] == "1"
                                   and r["qp_infeasible_steps"] == "0")]
    assert not bad, bad[:1]
