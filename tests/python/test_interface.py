"""The shipped FMUs keep the 0.3 interface: every variable of a 0.3 model description is still
there with the same value reference, causality, variability, type, unit and start, and its
range accepts at least what 0.3 accepted (the shared tuning rows took the widest range any model
had). The committed model descriptions are the code's (tests/generated_files.rs)."""

import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
MODELS = ["DobsccAcc", "AccVehicle", "DobsccServo", "ServoPlant"]


def variables(path):
    out = {}
    for sv in ET.parse(path).getroot().iter("ScalarVariable"):
        typed = next(iter(sv))
        out[sv.get("name")] = {
            "vr": sv.get("valueReference"),
            "causality": sv.get("causality"),
            "variability": sv.get("variability"),
            "type": typed.tag,
            "unit": typed.get("unit"),
            "start": typed.get("start"),
            "min": typed.get("min"),
            "max": typed.get("max"),
        }
    return out


@pytest.mark.parametrize("model", MODELS)
def test_the_0_3_interface_is_kept(model):
    old = variables(ROOT / "tests" / "interface-0.3" / f"{model}.xml")
    new = variables(ROOT / "fmu" / model / "modelDescription.xml")
    for name, was in old.items():
        assert name in new, f"{model}: {name} disappeared"
        now = new[name]
        for key in ["vr", "causality", "variability", "type", "unit", "start"]:
            assert now[key] == was[key], f"{model}.{name}: {key} {was[key]} -> {now[key]}"
        if was["min"] is not None:
            assert now["min"] is not None and float(now["min"]) <= float(was["min"]), (
                f"{model}.{name}: min {was['min']} -> {now['min']}"
            )
        if was["max"] is not None:
            assert now["max"] is not None and float(now["max"]) >= float(was["max"]), (
                f"{model}.{name}: max {was['max']} -> {now['max']}"
            )


def test_the_check_sees_a_changed_reference(tmp_path):
    """The comparison fails when a value reference moves (it is not vacuous)."""
    text = (ROOT / "fmu" / "DobsccAcc" / "modelDescription.xml").read_text()
    moved = text.replace('name="beta_c" valueReference="26"', 'name="beta_c" valueReference="99"')
    assert moved != text
    path = tmp_path / "md.xml"
    path.write_text(moved)
    old = variables(ROOT / "tests" / "interface-0.3" / "DobsccAcc.xml")
    assert variables(path)["beta_c"]["vr"] != old["beta_c"]["vr"]
