"""The packaged FMUs pass the tools masters use to check them."""

import os
import subprocess
import sys
import zipfile

import fmpy
import pytest
from fmpy.validation import validate_fmu
from lxml import etree

from conftest import ROOT
from fmu_helpers import REGISTERED

MODELS = REGISTERED


@pytest.mark.parametrize("model", MODELS)
def test_fmpy_validate_finds_no_problems(fmu_dir, model):
    problems = validate_fmu(os.path.join(fmu_dir, model + ".fmu"))
    assert problems == [], problems


@pytest.mark.parametrize("model", MODELS)
def test_fmutool_check_passes(fmu_dir, model):
    exe = os.path.join(os.path.dirname(sys.executable), "fmutool")
    r = subprocess.run([exe, "-input", os.path.join(fmu_dir, model + ".fmu"), "-check"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "ERROR" not in r.stdout + r.stderr


@pytest.mark.parametrize("model", MODELS)
def test_model_description_validates_against_the_fmi2_xsd(fmu_dir, model):
    xsd = os.path.join(os.path.dirname(fmpy.__file__), "schema", "fmi2", "fmi2ModelDescription.xsd")
    schema = etree.XMLSchema(file=xsd)
    with zipfile.ZipFile(os.path.join(fmu_dir, model + ".fmu")) as z:
        doc = etree.fromstring(z.read("modelDescription.xml"))
    assert schema.validate(doc), schema.error_log


@pytest.mark.parametrize("model", MODELS)
def test_packaged_layout_and_xml_equal_the_committed_generation(fmu_dir, model):
    with zipfile.ZipFile(os.path.join(fmu_dir, model + ".fmu")) as z:
        names = set(z.namelist())
        shipped = z.read("modelDescription.xml").decode()
    assert {"modelDescription.xml", f"binaries/linux64/{model}.so", "documentation/index.html"} <= names
    with open(os.path.join(ROOT, "fmu", model, "modelDescription.xml")) as f:
        assert shipped == f.read(), "shipped XML differs from fmu/<model>/modelDescription.xml"


@pytest.mark.parametrize("model", MODELS)
def test_every_variable_has_unit_description_and_declared_units(fmu_dir, model):
    md = fmpy.read_model_description(os.path.join(fmu_dir, model + ".fmu"))
    declared = {u.name for u in md.unitDefinitions}
    vrs = set()
    for v in md.modelVariables:
        assert v.description, v.name
        assert (v.type, v.valueReference) not in vrs, f"duplicate vr {v.valueReference}"
        vrs.add((v.type, v.valueReference))
        if v.type == "Real":
            assert v.unit in declared, f"{v.name}: unit {v.unit!r} not declared"
    ex = md.defaultExperiment
    start, stop, step = float(ex.startTime), float(ex.stopTime), float(ex.stepSize)
    assert start == 0.0 and stop > 0.0 and step > 0.0
    t_s = [v for v in md.modelVariables if v.name == "T_s"]
    if t_s:
        # A controller's default run is at most 1000 steps of T_s: fmpy keeps the step up to
        # 1000 output points (and doubles it beyond), and a step longer than T_s is refused.
        assert step == float(t_s[0].start) and stop / step <= 1000 + 1e-9, (step, stop)
    cs = md.coSimulation
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate and cs.canHandleVariableCommunicationStepSize


@pytest.mark.parametrize("model", MODELS)
def test_fmu_is_small(fmu_dir, model):
    """Release binaries ship without debug info."""
    assert os.path.getsize(os.path.join(fmu_dir, model + ".fmu")) < 1.5e6
