"""The FMI 3.0 FMUs (target/fmu3): validated against the FMI 3.0 schema, the same interface as
the FMI 2.0 FMUs, simulated by fmpy with and without event mode, the closed loops equal to the
FMI 2.0 loops, the samples on the time events, refusals and FMU states across processes."""

import json
import shutil
import os
import subprocess
import sys

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

import cosim
from fmu_helpers import REGISTERED, fmu_path

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TIME_VR = 0x7FFFFFFF


@pytest.fixture(scope="session")
def fmu3_dir(fmu_dir):
    """scripts/build-fmu (the fmu_dir fixture) writes both versions."""
    return os.path.join(ROOT, "target", "fmu3")


_ERRORS = []
_MESSAGES = []


def _log(env, status, category, message):
    text = message.decode(errors="replace")
    _MESSAGES.append((status, category.decode(), text))
    if status >= 3:
        _ERRORS.append(text)


class Fmu3:
    """One FMI 3.0 instance with variables addressed by name."""

    def __init__(self, path, event_mode=False, early_return=False, name="instance"):
        self.md = read_model_description(path)
        self.dir = extract(path)
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.s = FMU3Slave(guid=self.md.instantiationToken, unzipDirectory=self.dir,
                           modelIdentifier=self.md.coSimulation.modelIdentifier,
                           instanceName=name)
        self.s.instantiate(eventModeUsed=event_mode, earlyReturnAllowed=early_return,
                           logMessage=_log)

    def vr(self, *names):
        return [self.vars[n].valueReference for n in names]

    def init(self, stop=None, params=None):
        for n, v in (params or {}).items():
            if self.vars[n].type == "Int32":
                self.s.setInt32(self.vr(n), [int(v)])
            else:
                self.s.setFloat64(self.vr(n), [float(v)])
        self.s.enterInitializationMode(startTime=0.0, stopTime=stop)
        self.s.exitInitializationMode()

    def close(self):
        self.s.freeInstance()


def fails(fn, *args):
    try:
        fn(*args)
    except FMICallException:
        return True
    return False


@pytest.mark.parametrize("model", REGISTERED)
def test_fmpy_validates_every_fmi3_fmu(fmu3_dir, model):
    problems = validate_fmu(fmu_path(fmu3_dir, model))
    assert problems == [], problems
    md = read_model_description(fmu_path(fmu3_dir, model), validate=True)
    assert md.fmiVersion == "3.0"
    assert md.coSimulation.hasEventMode


@pytest.mark.parametrize("model", REGISTERED)
def test_fmi3_interface_is_the_fmi2_interface(fmu_dir, fmu3_dir, model):
    """Same names, value references, units, ranges, starts and dependencies, as Float64/Int32,
    plus the independent variable time."""
    md2 = read_model_description(fmu_path(fmu_dir, model))
    md3 = read_model_description(fmu_path(fmu3_dir, model))
    v3 = {v.name: v for v in md3.modelVariables}
    time = v3.pop("time")
    assert (time.causality, time.valueReference, time.unit) == ("independent", TIME_VR, "s")
    assert list(v3) == [v.name for v in md2.modelVariables]
    types = {"Real": "Float64", "Integer": "Int32"}
    for v in md2.modelVariables:
        w = v3[v.name]
        assert (w.valueReference, w.causality, w.variability, w.initial) == \
            (v.valueReference, v.causality, v.variability, v.initial), v.name
        assert w.type == types[v.type], v.name
        assert (w.unit, w.min, w.max, w.start, w.description) == \
            (v.unit, v.min, v.max, v.start, v.description), v.name
    deps2 = {u.variable.name: sorted(d.name for d in u.dependencies) for u in md2.outputs}
    deps3 = {u.variable.name: sorted(d.name for d in u.dependencies) for u in md3.outputs}
    assert deps2 == deps3
    assert md3.coSimulation.modelIdentifier == md2.coSimulation.modelIdentifier


@pytest.mark.parametrize("model", REGISTERED)
def test_fmu3_is_small(fmu3_dir, model):
    assert os.path.getsize(fmu_path(fmu3_dir, model)) < 1.5e6


@pytest.mark.parametrize("event_mode", [False, True])
@pytest.mark.parametrize("model", REGISTERED)
def test_fmpy_simulates_every_fmi3_fmu(fmu3_dir, model, event_mode):
    """fmpy's own master over the default experiment, at an output interval of the default step
    (T_s for a controller), with and without event mode."""
    path = fmu_path(fmu3_dir, model)
    md = read_model_description(path)
    step = float(md.defaultExperiment.stepSize)
    stop = min(float(md.defaultExperiment.stopTime), 400 * step)
    r = simulate_fmu(path, stop_time=stop, output_interval=step, use_event_mode=event_mode,
                     early_return_allowed=True)
    assert r["time"][-1] == pytest.approx(stop)
    for name in r.dtype.names:
        assert np.all(np.isfinite(r[name])), name


@pytest.mark.parametrize("event_mode", [False, True])
def test_acc_closed_loop_through_fmi3_equals_fmi2(fmu_dir, fmu3_dir, event_mode):
    r2, s2 = cosim.run(stop=20.0, fmu_dir=fmu_dir)
    r3, s3 = cosim.run(stop=20.0, fmu_dir=fmu3_dir, event_mode=event_mode)
    assert len(r2) == len(r3) == 2000
    worst = max(abs(a[k] - b[k]) for a, b in zip(r2, r3) for k in a)
    assert worst <= 1e-12, worst
    assert s3["certified"] and s3["min_h"] == pytest.approx(s2["min_h"], abs=1e-12)


@pytest.mark.parametrize("model", ["servo", "acc_lag", "dc_motor"])
@pytest.mark.parametrize("event_mode", [False, True])
def test_every_registered_closed_loop_through_fmi3_equals_fmi2(fmu_dir, fmu3_dir, model,
                                                                 event_mode):
    c2, r2, s2 = cosim.run_pair(model, stop=2.0, fmu_dir=fmu_dir)
    c3, r3, s3 = cosim.run_pair(model, stop=2.0, fmu_dir=fmu3_dir, event_mode=event_mode)
    assert c2 == c3 and len(r2) == len(r3) > 0
    worst = max(abs(a[k] - b[k]) for a, b in zip(r2, r3) for k in a)
    assert worst <= 1e-9, worst
    assert s3["certified"] == s2["certified"]


def test_event_mode_samples_land_on_the_time_events(fmu3_dir):
    """A master on a 3 ms grid with early return: the controller stops it exactly at each
    sample k T_s (T_s = 10 ms), reports the next as nextEventTime, and holds its outputs
    between samples whatever inputs arrive; the plant is stepped on the master's grid."""
    c = Fmu3(fmu_path(fmu3_dir, "DobsccAcc"), event_mode=True, early_return=True)
    p = Fmu3(fmu_path(fmu3_dir, "AccVehicle"))
    try:
        c.init(stop=1.0)
        p.init(stop=1.0)
        T = 0.01
        t, samples, events, holds_ok = 0.0, [], [], True
        pv = p.vr("v", "z", "v_l")
        while t < 1.0 - 1e-12:
            x = p.s.getFloat64(pv)
            if not samples or events and events[-1] == t:
                # Event Mode at a sample: measurements in, the sample out.
                c.s.setFloat64(c.vr("v", "z", "v_l"), x)
                _, _, _, _, defined, nxt = c.s.updateDiscreteStates()
                assert defined and nxt == pytest.approx(t + T, abs=1e-12)
                u = c.s.getFloat64(c.vr("u"))[0]
                samples.append(t)
                c.s.enterStepMode()
            else:
                # Step Mode: new inputs do not resample; u holds.
                c.s.setFloat64(c.vr("v", "z", "v_l"), x)
                holds_ok &= c.s.getFloat64(c.vr("u"))[0] == u
            p.s.setFloat64(p.vr("u"), [u])
            h = min(0.003, 1.0 - t)
            event, _, early, last = c.s.doStep(t, h)
            p.s.doStep(t, last - t)
            t = last
            if event:
                events.append(t)
                c.s.enterEventMode()
        assert holds_ok
        assert len(samples) == 100
        for k, s in enumerate(samples):
            assert s == pytest.approx(k * T, abs=1e-12), (k, s)
        assert events == pytest.approx([k * T for k in range(1, 101)], abs=1e-12)
    finally:
        c.close()
        p.close()


def _nan_refused(c):
    assert fails(c.s.setFloat64, c.vr("v"), [float("nan")])


def _inf_refused(c):
    assert fails(c.s.setFloat64, c.vr("v"), [float("inf")])


def _long_step_refused(c):
    assert fails(c.s.doStep, 0.0, 0.02), "a step longer than T_s without early return"
    assert "exceeds T_s" in _ERRORS[-1]


def _event_mode_refused(c):
    assert fails(c.s.enterEventMode), "not instantiated for event mode"


def test_fmi3_refuses_non_finite_and_out_of_range_values_and_bad_sequences(fmu3_dir):
    for refused in (_nan_refused, _inf_refused, _long_step_refused, _event_mode_refused):
        c = Fmu3(fmu_path(fmu3_dir, "DobsccAcc"))
        try:
            c.init(stop=1.0)
            refused(c)
        finally:
            c.close()
    c = Fmu3(fmu_path(fmu3_dir, "DobsccAcc"))
    try:
        assert fails(c.s.setFloat64, c.vr("beta_c"), [-1.0])
        assert any("outside its range" in e for e in _ERRORS[-1:]), _ERRORS[-1:]
    finally:
        c.close()


def _resume(fmu3_dir, blob_path, steps):
    """In a fresh process: deserialize the state, run `steps` samples of the ACC at constant
    measurements, print the outputs."""
    code = f"""
import json, sys
sys.path.insert(0, {os.path.dirname(os.path.abspath(__file__))!r})
sys.path.insert(0, {os.path.join(ROOT, 'scripts')!r})
from test_fmi3 import Fmu3, drive
c = Fmu3({fmu_path(fmu3_dir, 'DobsccAcc')!r}, event_mode=True)
blob = open({blob_path!r}, 'rb').read()
state = c.s.deserializeFMUState(blob)
c.s.setFMUState(state)
print(json.dumps(drive(c, 0.5, {steps})))
"""
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def drive(c, t, steps, T=0.01):
    """`steps` samples in event mode from Event Mode at time t; returns the u of each."""
    us = []
    for k in range(steps):
        c.s.setFloat64(c.vr("v", "z", "v_l"), [20.0 - 0.01 * k, 80.0 - 0.05 * k, 14.0])
        c.s.updateDiscreteStates()
        us.append(c.s.getFloat64(c.vr("u"))[0])
        c.s.enterStepMode()
        c.s.doStep(t + k * T, T)
        c.s.enterEventMode()
    return us


def test_fmi3_state_resumes_in_another_process_and_corruption_is_refused(fmu3_dir, tmp_path):
    c = Fmu3(fmu_path(fmu3_dir, "DobsccAcc"), event_mode=True)
    try:
        c.init(stop=10.0)
        drive(c, 0.0, 50)
        state = c.s.getFMUState()
        blob = bytes(c.s.serializeFMUState(state))
        (tmp_path / "state.bin").write_bytes(blob)
        here = drive(c, 0.5, 20)
        there = _resume(fmu3_dir, str(tmp_path / "state.bin"), 20)
        assert here == there
        bad = bytearray(blob)
        bad[40] ^= 0x10
        assert fails(c.s.deserializeFMUState, bytes(bad))
        assert "corrupted" in _ERRORS[-1]
    finally:
        c.close()


def test_cosim_cli_runs_the_fmi3_loop_in_event_mode(fmu3_dir, tmp_path):
    out = tmp_path / "s.json"
    subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "cosim.py"), "--fmi", "3",
                    "--event-mode", "--substeps", "5", "--stop", "5", "--summary", str(out)],
                   check=True, capture_output=True)
    s = json.loads(out.read_text())
    assert s["certified"] and s["min_h"] > 0
    r = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "cosim.py"),
                        "--event-mode", "--stop", "1"], capture_output=True, text=True)
    assert r.returncode == 2 and "--fmi 3" in r.stderr


# The robustness suite of the FMI 2.0 FMUs (test_fmi_robustness.py), over the FMI 3.0 boundary.

def outputs(f):
    return [v.name for v in f.md.modelVariables if v.causality == "output" and v.type == "Float64"]


def inputs(f):
    return [v.name for v in f.md.modelVariables if v.causality == "input"]


def plain_run(f, t0, steps):
    """`steps` communication steps of the default step from t0 at the inputs' start values;
    the outputs after each."""
    h = float(f.md.defaultExperiment.stepSize)
    rows = []
    for k in range(steps):
        names = inputs(f)
        f.s.setFloat64(f.vr(*names), [float(f.vars[n].start) * (1 + 0.01 * k) for n in names])
        rows.append(list(f.s.getFloat64(f.vr(*outputs(f)))))
        f.s.doStep(t0 + k * h, h)
    return rows


@pytest.mark.parametrize("model", REGISTERED)
def test_fmi3_nan_and_infinite_values_are_refused_for_every_real_variable(fmu3_dir, model):
    md = read_model_description(fmu_path(fmu3_dir, model))
    for v in md.modelVariables:
        if v.type != "Float64" or v.causality not in ("input", "parameter"):
            continue
        for bad in (float("nan"), float("inf"), -float("inf")):
            f = Fmu3(fmu_path(fmu3_dir, model))
            try:
                assert fails(f.s.setFloat64, [v.valueReference], [bad]), (v.name, bad)
                assert "not finite" in _ERRORS[-1], _ERRORS[-1]
            finally:
                f.close()


@pytest.mark.parametrize("model", REGISTERED)
def test_fmi3_calls_in_the_wrong_state_return_error(fmu3_dir, model):
    path = fmu_path(fmu3_dir, model)
    for call in (lambda f: f.s.doStep(0.0, 0.001),
                 lambda f: f.s.exitInitializationMode(),
                 lambda f: f.s.updateDiscreteStates(),
                 lambda f: f.s.enterStepMode(),
                 lambda f: f.s.getFloat64(f.vr(outputs(f)[0]))):
        f = Fmu3(path)
        try:
            assert fails(call, f)
            assert "illegal call sequence" in _ERRORS[-1], _ERRORS[-1]
        finally:
            f.close()
    f = Fmu3(path)
    try:
        f.init()
        assert fails(f.s.enterInitializationMode)
    finally:
        f.close()


@pytest.mark.parametrize("model", REGISTERED)
def test_fmi3_truncated_corrupted_or_foreign_state_is_refused(fmu3_dir, model):
    f = Fmu3(fmu_path(fmu3_dir, model))
    other = "AccVehicle" if model != "AccVehicle" else "DobsccAcc"
    g = Fmu3(fmu_path(fmu3_dir, other))
    try:
        f.init()
        g.init()
        blob = bytes(f.s.serializeFMUState(f.s.getFMUState()))
        foreign = bytes(g.s.serializeFMUState(g.s.getFMUState()))
        for bad, why in ((blob[:-9], "short"), (blob[:30], "short"),
                         (blob[:50] + bytes([blob[50] ^ 4]) + blob[51:], "corrupted"),
                         (foreign, "another model"), (b"FMI2STA\0" + blob[8:], "magic")):
            assert fails(f.s.deserializeFMUState, bad), why
    finally:
        f.close()
        g.close()


@pytest.mark.parametrize("model", REGISTERED)
def test_fmi3_reset_and_a_second_instance_repeat_the_run(fmu3_dir, model):
    path = fmu_path(fmu3_dir, model)
    f, g = Fmu3(path), Fmu3(path, name="second")
    try:
        f.init()
        g.init()
        first = plain_run(f, 0.0, 30)
        f.s.reset()
        f.init()
        again = plain_run(f, 0.0, 30)
        other = plain_run(g, 0.0, 30)
        assert first == again == other
    finally:
        f.close()
        g.close()


@pytest.mark.parametrize("model", ["DobsccAcc", "AccVehicle", "DobsccServo", "DobsccAccLag"])
def test_fmi3_plain_state_resumes_bit_identically_in_another_process(fmu3_dir, model, tmp_path):
    path = fmu_path(fmu3_dir, model)
    f = Fmu3(path)
    try:
        f.init()
        plain_run(f, 0.0, 20)
        blob = bytes(f.s.serializeFMUState(f.s.getFMUState()))
        (tmp_path / "s.bin").write_bytes(blob)
        h = float(f.md.defaultExperiment.stepSize)
        here = plain_run(f, 20 * h, 20)
        code = f"""
import json, sys
sys.path.insert(0, {os.path.dirname(os.path.abspath(__file__))!r})
sys.path.insert(0, {os.path.join(ROOT, 'scripts')!r})
from test_fmi3 import Fmu3, plain_run
f = Fmu3({path!r})
f.s.setFMUState(f.s.deserializeFMUState(open({str(tmp_path / 's.bin')!r}, 'rb').read()))
print(json.dumps(plain_run(f, 20 * {h!r}, 20)))
"""
        out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                             text=True)
        assert json.loads(out.stdout) == here
    finally:
        f.close()


def test_fmi3_unknown_log_category_is_a_warning_and_logging_filters(fmu3_dir):
    f = Fmu3(fmu_path(fmu3_dir, "DobsccAcc"))
    try:
        seen = len(_MESSAGES)
        f.s.setDebugLogging(True, ["logEvents", "noSuchCategory"])
        f.init()
        new = _MESSAGES[seen:]
        assert any(st == 1 and "noSuchCategory" in m for st, _, m in new), new
        assert any(c == "logEvents" and "initialized at t = 0" in m for _, c, m in new), new
        assert not [c for _, c, _ in new if c == "logAll"], "logAll is off"
    finally:
        f.close()
    g = Fmu3(fmu_path(fmu3_dir, "DobsccAcc"))
    try:
        seen = len(_MESSAGES)
        g.init()
        assert _MESSAGES[seen:] == [], "logging off: nothing below an error"
    finally:
        g.close()


def test_reference_fmusim_runs_every_fmi3_fmu_alone(fmu3_dir, thermal_fmus):
    """The Reference-FMUs' fmusim, where one is installed ($FMUSIM or PATH): no package
    registry distributes it, so a machine without it skips this test and says so."""
    fmusim = os.environ.get("FMUSIM") or shutil.which("fmusim")
    if not fmusim:
        pytest.skip("no fmusim here ($FMUSIM or PATH): build it from the Reference-FMUs sources")
    r = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "fmusim_check.py"),
                        "--fmusim", fmusim, "--fmu-dir", fmu3_dir], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    assert r.stdout.count("| ok |") >= 2 * len(REGISTERED)
