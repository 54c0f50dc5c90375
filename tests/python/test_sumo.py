"""scripts/sumo-loop on the bundled SUMO scenarios, short and seeded: no collisions, h >= 0
between samples for in-class leads, every follower of an emergency stop at least d_standstill
behind its leader at every SUMO step length, cut-ins recorded as recoveries, the comparison
with SUMO's own models, and the script's error paths. The SUMO venv (.venv-sumo) is made on
first use."""

import json
import os
import subprocess

import pytest

from conftest import ROOT

LOOP = os.path.join(ROOT, "scripts", "sumo-loop")
SCEN = os.path.join(ROOT, "scenarios")
D_STANDSTILL = 2.0


def loop(tmp_path, *args, check=True):
    out = tmp_path / "out"
    r = subprocess.run([LOOP, *args, "--out", str(out)], capture_output=True, text=True,
                       timeout=900)
    if check:
        assert r.returncode == 0, r.stdout + r.stderr
        return json.loads((out / "summary.json").read_text()), out
    return r


@pytest.fixture(scope="module")
def sumo_ready(fmu_dir):
    """The venv and the FMUs, made once (the first call installs Eclipse SUMO)."""
    r = subprocess.run([LOOP, "--help"], capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr
    return True


@pytest.mark.parametrize("step", ["0.01", "0.1", "1.0"])
def test_platoon_of_eight_stops_at_least_d_standstill_behind_an_emergency_stop(
        sumo_ready, tmp_path, step):
    s, out = loop(tmp_path, "--sumocfg", os.path.join(SCEN, "platoon", "platoon.sumocfg"),
                  "--profile", os.path.join(ROOT, "tests", "python", "data", "emergency.profile.csv"),
                  "--step-length", step, "--stop", "60")
    assert s["collisions"] == 0
    assert len(s["vehicles"]) == 8
    for v in s["vehicles"]:
        assert v["certified"], v
        assert v["min_h"] >= 0, v
        assert v["stopped_gap"] is not None and v["stopped_gap"] >= D_STANDSTILL, v
        assert v["lead_out_of_class_steps"] == 0
    assert (out / "time_space.png").stat().st_size > 10000
    assert "| f8 |" in (out / "summary.md").read_text()


@pytest.mark.parametrize("step", ["0.1", "1.0"])
def test_ring_road_waves_in_class_and_no_collision(sumo_ready, tmp_path, step):
    s, _ = loop(tmp_path, "--sumocfg", os.path.join(SCEN, "ring", "ring.sumocfg"),
                "--step-length", step, "--stop", "30")
    assert s["collisions"] == 0
    assert {v["id"] for v in s["vehicles"]} == {"d2", "d8", "d13", "d19"}
    for v in s["vehicles"]:
        assert v["certified"] and v["min_h"] >= 0 and v["min_gap"] > 0, v


def test_highway_cut_ins_are_recovered_and_certified_again_and_nobody_collides(sumo_ready,
                                                                               tmp_path):
    """Cut-ins and departures are new leaders, announced with lead_changed: a start outside
    h is a recovery with the proper response (no full braking), certified again once h is
    back; no leader change ever marks its follower uncertified."""
    s, _ = loop(tmp_path, "--sumocfg", os.path.join(SCEN, "highway", "highway.sumocfg"),
                "--stop", "25")
    assert s["collisions"] == 0
    cut = [v for v in s["vehicles"] if v["recoveries"]]
    assert cut, "the highway makes at least one start outside the safe set"
    for v in cut:
        assert all(r["h"] < 0 for r in v["recoveries"])
        assert v["segments_certified"] >= len(v["recoveries"]), v
        assert v["peak_decel"] < 3.0, v
    for v in s["vehicles"]:
        assert v["min_gap"] > 0, v
        assert v["certified"], v
        assert v["fallback_samples"] == 0, v
        assert v["segments"] == v["leader_changes"], v


def test_euler_update_is_reported_as_a_lead_outside_the_class(sumo_ready, tmp_path):
    s, _ = loop(tmp_path, "--sumocfg", os.path.join(SCEN, "platoon", "platoon.sumocfg"),
                "--update", "euler", "--stop", "25")
    assert s["collisions"] == 0
    first = next(v for v in s["vehicles"] if v["id"] == "f1")
    assert first["lead_out_of_class_steps"] > 0 and not first["certified"]
    assert "Euler" in first["why"]
    assert all(v["certified"] for v in s["vehicles"] if v["id"] != "f1"), \
        "a dobscc lead is integrated exactly: in class"


def test_comparison_with_sumo_models(sumo_ready, tmp_path):
    s, out = loop(tmp_path, "--sumocfg", os.path.join(SCEN, "platoon", "platoon.sumocfg"),
                  "--stop", "20", "--compare", "acc,cacc")
    models = [c["model"] for c in s["compare"]]
    assert models == ["dobscc", "acc", "cacc"]
    for c in s["compare"]:
        assert c["collisions"] >= 0 and c["min_gap"] is not None
        assert c["string_stability"] is not None and c["max_jerk"] >= 0
        assert len(c["vehicles"]) == 8
    assert "| cacc |" in (out / "summary.md").read_text()


def test_bad_input_is_one_line_and_exit_2(sumo_ready, tmp_path):
    broken = tmp_path / "broken.sumocfg"
    broken.write_text("<configuration><input>")
    nonet = tmp_path / "nonet.sumocfg"
    (tmp_path / "r.rou.xml").write_text('<routes><vType id="dobscc"/></routes>')
    nonet.write_text('<configuration><input><net-file value="missing.net.xml"/>'
                     '<route-files value="r.rou.xml"/></input></configuration>')
    cases = [
        (["--sumocfg", str(tmp_path / "none.sumocfg")], "no such file"),
        (["--sumocfg", str(broken)], "not well-formed"),
        (["--sumocfg", os.path.join(SCEN, "ring", "ring.sumocfg"), "--vtype", "nosuch"],
         "no vType 'nosuch'"),
        (["--sumocfg", str(nonet)], "SUMO did not start"),
        (["--sumocfg", os.path.join(SCEN, "ring", "ring.sumocfg"), "--compare", "wiedemann"],
         "unknown"),
    ]
    for args, words in cases:
        r = loop(tmp_path, *args, check=False)
        assert r.returncode == 2, (args, r.stderr)
        lines = [l for l in r.stderr.splitlines() if l.strip()]
        assert len(lines) == 1 and words in lines[0], (args, r.stderr)


def test_readme_sumo_table_is_the_measured_one():
    """The README's table comes from scripts/sumo_results.py (which rewrites it) and shows no
    dobscc collision at any SUMO step in any bundled scenario."""
    text = open(os.path.join(ROOT, "README.md")).read()
    block = text.split("<!-- BEGIN SUMO -->")[1].split("<!-- END SUMO -->")[0]
    rows = [r for r in block.splitlines() if r.startswith("| ") and not r.startswith("| scenario")]
    seen = {(r.split("|")[1].strip(), r.split("|")[2].strip()) for r in rows}
    assert seen == {(s, t) for s in ("platoon", "highway", "ring") for t in ("0.01", "0.1", "1.0")}
    for r in rows:
        assert r.split("|")[3].strip().startswith("0 ("), r
    assert os.path.getsize(os.path.join(ROOT, "docs", "figures", "sumo_platoon_time_space.png")) > 10000
    assert "| platoon |" in open(os.path.join(ROOT, "docs", "sumo-results.md")).read()
