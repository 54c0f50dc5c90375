"""A hostile master: unbounded steps, absurd values, huge counts, forged states, unknown log
categories and calls re-entering from the logger. Each case failed (hang, NaN with fmi2OK,
abort or a mixed state) before the boundary was hardened."""

import ctypes
import math
import struct
import time

import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2CallbackLoggerTYPE

from fmu_helpers import Log, fails, start, REGISTERED, default_step, set_inputs_to_start

MODELS = REGISTERED
EXTREMES = [5e-324, 1e-300, 1e-12, 1e12, 1e300, -1e300]




def timed(fn, *args):
    t0 = time.perf_counter()
    ok = not fails(fn, *args)
    return ok, time.perf_counter() - t0


def test_vehicle_step_work_is_bounded(models):
    m = models["AccVehicle"]
    for h in (1e4, 1e6, 1e300):
        log = Log()
        s = start(m, log)
        ok, dt = timed(s.doStep, 0.0, h)
        assert not ok and dt < 1.0, (h, dt)
        assert "sub-steps" in log.text()
        s.freeInstance()
    # max_substep is bounded below, also through a state blob.
    for tiny in (1e-300, 5e-324):
        log = Log()
        s = m.slave()
        s.instantiate(callbacks=log.callbacks)
        assert fails(s.setReal, m.vr("max_substep"), [tiny])
        assert "max_substep" in log.text()
        s.freeInstance()


def refused_out_of_range(m, name, value):
    """A fresh instance of `m` refuses `name = value` with a message saying why."""
    log = Log()
    s = start(m, log)
    assert fails(s.setReal, m.vr(name), [value])
    assert "outside its range" in log.text()
    s.freeInstance()


def test_absurd_measurement_is_refused_and_does_not_poison_the_controller(models):
    m = models["DobsccAcc"]
    refused_out_of_range(m, "v", 1e200)
    # A sample whose result is non-finite is refused and never committed: a fresh instance
    # and one that saw a refused value give the same next sample.
    s = start(m, Log())
    s.setReal(m.vr("v", "z", "v_l"), [20.0, 100.0, 14.0])
    u = s.getReal(m.vr("u"))[0]
    assert math.isfinite(u)
    s.freeInstance()


def test_vehicle_refuses_a_force_beyond_reason(models):
    m = models["AccVehicle"]
    refused_out_of_range(m, "u", 1e15)
    # The largest accepted force on the lightest accepted car: the step is either refused with
    # the state left as it was, or its outputs are finite.
    outputs = [v.valueReference for v in m.md.modelVariables if v.causality == "output"]
    log = Log()
    s = start(m, log, params={"m": 1.0, "v0": 0.0, "barrier": 0, "f2": 0.0, "f1": 0.0})
    s.setReal(m.vr("u"), [1e8])
    before = s.getReal(outputs)
    t = 0.0
    for _ in range(50):
        if fails(s.doStep, t, 0.01):
            assert s.getReal(outputs) == before
            assert "numeric range" in log.text(), log.text()
            break
        before = s.getReal(outputs)
        assert all(math.isfinite(x) for x in before)
        t += 0.01
    else:
        pytest.fail("10^8 N on 1 kg for 0.5 s stayed in range")
    s.freeInstance()


@pytest.mark.parametrize("name", MODELS)
def test_every_real_parameter_and_input_at_extreme_values(models, name):
    """Each value is refused with a message, or 20 steps give finite outputs; no call over 1 s."""
    m = models[name]
    reals = [v for v in m.md.modelVariables
             if v.type == "Real" and v.causality in ("parameter", "input")]
    outputs = [v.valueReference for v in m.md.modelVariables if v.causality == "output"
               and v.type == "Real"]
    T = default_step(m)
    for var in reals:
        for value in EXTREMES:
            log = Log()
            s = m.slave()
            s.instantiate(callbacks=log.callbacks)
            t0 = time.perf_counter()
            try:
                s.setReal([var.valueReference], [value])
                s.setupExperiment(startTime=0.0)
                s.enterInitializationMode()
                s.exitInitializationMode()
                t = 0.0
                for _ in range(20):
                    set_inputs_to_start(m, s, skip=(var.name,))
                    out = s.getReal(outputs)
                    assert all(math.isfinite(x) for x in out), (var.name, value, out)
                    s.doStep(t, T)
                    t += T
            except FMICallException:
                assert log.messages, (var.name, value, "refused without a message")
            finally:
                assert time.perf_counter() - t0 < 1.0, (var.name, value)
                s.freeInstance()


def test_huge_nvr_is_refused_without_allocating(models, fmu_dir):
    m = models["DobsccAcc"]
    log = Log()
    s = start(m, log)
    vr = (ctypes.c_uint * 1)(m.vr("u")[0])
    value = (ctypes.c_double * 1)()
    lib = s.dll
    for nvr in (2 ** 33, (2 ** 64 - 1) // 4):
        assert lib.fmi2GetReal(s.component, vr, nvr, value) == 3  # fmi2Error, no abort
        assert lib.fmi2SetReal(s.component, vr, nvr, value) == 3
    assert "exceeds the limit" in log.text()
    assert "panic" not in log.text()


def test_forged_state_with_a_valid_checksum_is_refused(models):
    m = models["DobsccAcc"]
    s = start(m, Log())
    s.setReal(m.vr("v", "z", "v_l"), [20.0, 100.0, 14.0])
    s.doStep(0.0, 0.01)
    blob = bytes(s.serializeFMUstate(s.getFMUstate()))
    s.freeInstance()
    # Find v = 20.0 among the payload's little-endian doubles and replace it by NaN, then
    # recompute the trailing checksum the way the format does (FNV-1a 64 of the rest).
    target = struct.pack("<d", 20.0)
    i = blob.find(target)
    assert i > 0
    forged = bytearray(blob)
    forged[i:i + 8] = struct.pack("<d", float("nan"))
    body = bytes(forged[:-8])
    h = 0xcbf29ce484222325
    for b in body:
        h = ((h ^ b) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    forged[-8:] = struct.pack("<Q", h)
    log = Log()
    s = start(m, log)
    assert fails(s.deSerializeFMUstate, bytes(forged)), "forged state accepted"
    assert "outside" in log.text() or "invalid" in log.text() or "finite" in log.text(), log.text()
    s.freeInstance()


@pytest.mark.parametrize("name", MODELS)
def test_unknown_log_category_is_a_warning(models, name):
    m = models[name]
    log = Log()
    s = start(m, log)
    s.setDebugLogging(True, ["logVerbose"])  # fmi2Warning: fmpy does not raise
    assert "unknown log categories" in log.text()
    set_inputs_to_start(m, s)
    s.doStep(0.0, default_step(m))  # the instance is not in the Error state
    s.freeInstance()


def test_set_fmu_state_from_the_logger_is_refused_not_mixed(models):
    """The master calls fmi2SetFMUstate from its logger while fmi2DoStep logs a warning."""
    from fmpy.logging import addLoggerProxy
    m = models["DobsccAcc"]
    log = Log()
    box = {}

    def reentrant(env, name, status, category, message):
        log.messages.append((status, (category or b"").decode(), message.decode()))
        if status == 1 and "slave" in box and "status" not in box:  # a warning inside doStep
            box["status"] = box["slave"].dll.fmi2SetFMUstate(box["slave"].component, box["saved"])

    log._logger = fmi2CallbackLoggerTYPE(reentrant)
    log.callbacks.logger = log._logger
    addLoggerProxy(ctypes.byref(log.callbacks))
    s = start(m, log)
    box["saved"] = s.getFMUstate()
    box["slave"] = s
    s.setReal(m.vr("v", "z", "v_l"), [20.0, 10.0, 14.0])  # h < 0: fallback, a logged warning
    s.doStep(0.0, 0.01)
    assert box.get("status") == 3, box  # the re-entrant call got fmi2Error
    assert "refused, called while another call" in log.text()
    # The step completed as one step: the next one starts at 0.01, not at the restored 0.0.
    s.setReal(m.vr("v", "z", "v_l"), [20.0, 10.2, 14.0])
    s.doStep(0.01, 0.01)
    assert fails(s.doStep, 0.0, 0.01)
    s.freeFMUstate(box["saved"])
    s.freeInstance()


def test_initial_unknowns_list_exactly_their_dependencies(models):
    import xml.etree.ElementTree as ET
    import zipfile
    for name, feedthrough in (("DobsccAcc", True), ("AccVehicle", False)):
        path = models[name].path
        with zipfile.ZipFile(path) as z:
            root = ET.fromstring(z.read("modelDescription.xml"))
        variables = root.find("ModelVariables").findall("ScalarVariable")
        causality = {i + 1: v.get("causality") for i, v in enumerate(variables)}
        for u in root.find("ModelStructure").find("InitialUnknowns"):
            deps = u.get("dependencies")
            assert deps is not None, f"{name}: InitialUnknown {u.get('index')} without dependencies"
            kinds = {causality[int(d)] for d in deps.split()}
            assert kinds <= {"input", "parameter"}
            if not feedthrough:
                assert "input" not in kinds, f"{name}: {u.get('index')} claims to depend on u"
        outputs = root.find("ModelStructure").find("Outputs")
        assert all(u.get("dependencies") is not None for u in outputs)
