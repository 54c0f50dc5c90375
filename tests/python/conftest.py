"""Shared fixtures: the packaged FMUs (built once per session) and the native CLI."""

import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))


@pytest.fixture(scope="session")
def fmu_dir():
    subprocess.run([os.path.join(ROOT, "scripts", "build-fmu")], check=True, stdout=subprocess.DEVNULL)
    return os.path.join(ROOT, "target", "fmu")


@pytest.fixture(scope="session")
def thermal_fmus():
    """The worked example's FMUs (examples/thermal), packaged once per session, both FMI
    versions (target/fmu and target/fmu3)."""
    subprocess.run([os.path.join(ROOT, "scripts", "build-fmu"), "--package", "thermal-chamber",
                    "--files-bin", "thermal-fmu-files", "--fmi3-files-bin", "thermal-fmu3-files"],
                   check=True, stdout=subprocess.DEVNULL)
    d = os.path.join(ROOT, "target", "fmu")
    return {n: os.path.join(d, n + ".fmu") for n in ("ThermalController", "ThermalPlant")}


@pytest.fixture(scope="session")
def battery_fmus():
    """The second worked example's FMUs (examples/battery), packaged once per session into
    their own folders (target/battery-fmu and target/battery-fmu3), both FMI versions."""
    out = os.path.join(ROOT, "target", "battery-fmu")
    subprocess.run([os.path.join(ROOT, "scripts", "build-fmu"), "--package", "battery-pack",
                    "--files-bin", "battery-fmu-files", "--fmi3-files-bin", "battery-fmu3-files",
                    "--out", out], check=True, stdout=subprocess.DEVNULL)
    return {"2": out, "3": out + "3"}


@pytest.fixture(scope="session")
def dobscc_cli():
    subprocess.run(["cargo", "build", "--release", "--quiet", "--bin", "dobscc"], cwd=ROOT, check=True)
    return os.path.join(ROOT, "target", "release", "dobscc")


@pytest.fixture(scope="module")
def models(fmu_dir):
    """Every packaged FMU, unzipped once per test module."""
    from fmu_helpers import REGISTERED, Model, fmu_path
    ms = {name: Model(fmu_path(fmu_dir, name)) for name in REGISTERED}
    yield ms
    for m in ms.values():
        m.close()
