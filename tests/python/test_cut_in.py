"""A car cutting in ahead of DobsccAcc through both FMUs in an fmpy master loop (FMI 2.0 and
3.0): AccVehicle's lead_changed reaches the controller, the cut-in (h < 0) is answered by the
proper response with the collision barrier certified, no full braking, h certified again, the
same numbers as the native loop and across FMI versions, and a lead that leaves the road (the
next car far ahead) never uncertifies the follower."""

import os

import numpy as np
import pytest

import cosim
from test_closed_loop import native_rows

# 25 m/s behind a far lead; at t = 5 s a car 20 m ahead at 20 m/s takes its place.
CUT_IN = {"v0": 25.0, "v_l0": 25.0, "v_d": 25.0, "veh.z0": 200.0,
          "cut_in_gap": 20.0, "cut_in_t": 5.0, "cut_in_v": 20.0}
# The lead leaves: the next car 150 m ahead at 30 m/s.
DEPARTURE = {**CUT_IN, "cut_in_gap": 150.0, "cut_in_v": 30.0, "veh.z0": 60.0}


@pytest.fixture(scope="module")
def fmu3_dir(fmu_dir):
    return os.path.join(os.path.dirname(fmu_dir), "fmu3")


@pytest.fixture(scope="module")
def cut_in(fmu_dir, fmu3_dir):
    return {v: cosim.run("dobscc-sampled", 0.01, 40.0, CUT_IN, fmu_dir=d)
            for v, d in (("2", fmu_dir), ("3", fmu3_dir))}


def test_the_cut_in_is_a_recovery_without_full_braking(cut_in):
    rows, s = cut_in["2"]
    at = next(i for i, r in enumerate(rows) if r["t"] >= 5.0 - 1e-9 and r["h"] < 0)
    assert all(r["certified"] for r in rows[:at]), "certified until the cut-in"
    assert rows[at]["h"] < 0 and not rows[at]["certified"]
    assert s["qp_infeasible_steps"] == 0, "no full braking"
    need = 5.0 ** 2 / (2 * (20.0 - 2.0))
    decel = [-(r["u_bar"] - (0.1 + 5 * r["v"] + 0.25 * r["v"] ** 2)) / 1650.0 for r in rows[at:]]
    assert max(decel) <= max(1.5 * need, 3.0), max(decel)
    # h_c certified (no collision until the next sample) while h is restored ...
    assert any(r["certified_set"] == 1 for r in rows[at:])
    assert all(r["h_min"] > -60 and r["z"] > 2.0 for r in rows[at:])
    # ... and h certified again within 5 s of its return, and from then on.
    back = next(i for i in range(at, len(rows)) if rows[i]["h"] >= 0)
    again = next(i for i in range(back, len(rows)) if rows[i]["certified"])
    assert rows[again]["t"] - rows[back]["t"] <= 5.0
    assert all(r["certified"] and r["certified_set"] == 2 for r in rows[again:])
    assert not s["certified"], "the run as a whole was not certified from its first sample"


def test_fmi_3_and_the_native_loop_give_the_same_numbers(cut_in, dobscc_cli):
    (rows2, _), (rows3, _) = cut_in["2"], cut_in["3"]
    args = []
    for k, v in CUT_IN.items():
        args += ["--set", f"{k}={v}"]
    native = native_rows(dobscc_cli, ["--t-end", "40", *args])
    assert len(native) == len(rows2) == len(rows3)
    for key in ("u", "v", "z"):
        a = np.array([r[key] for r in rows2])
        b = np.array([float(r[key]) for r in native])
        c = np.array([r[key] for r in rows3])
        assert np.max(np.abs(a - b) / np.maximum(np.abs(b), 1.0)) < 1e-9, key
        assert np.array_equal(a, c), key


def test_a_lead_that_leaves_never_uncertifies_its_follower(fmu_dir):
    rows, s = cosim.run("dobscc-sampled", 0.01, 20.0, DEPARTURE, fmu_dir=fmu_dir)
    assert rows[0]["certified"]
    assert any(r["z"] > 140 for r in rows), "the next car is the new lead"
    assert s["certified"], [r["t"] for r in rows if not r["certified"]][:5]
