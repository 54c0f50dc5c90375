"""FMI 2.0 behaviour of both FMUs under fmpy's FMU2Slave: GUID, state machine, invalid values,
instances, FMU state and serialization, reset, load cycles and random call sequences."""

import math
import os
import random
import subprocess
import sys
import time

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from conftest import ROOT
from fmu_helpers import (REGISTERED, Log, Model, controller_plant_pairs, default_step, fails, fmu_path,
                        loop_step, set_inputs_to_start, start)

MODELS = REGISTERED




def closed_loop(pair_, steps, t0=0.0):
    """Steps an initialized controller/plant pair at T_s; returns the (u, plant outputs) trace."""
    c, p = pair_
    T = default_step(c.model)
    out, t = [], t0
    for _ in range(steps):
        out.append(loop_step(c.model, c.slave, p.model, p.slave, t, T))
        t += T
    return out, t


class Inst:
    def __init__(self, model, slave):
        self.model, self.slave = model, slave


PAIRS = controller_plant_pairs(MODELS, lambda n: Model(os.path.join(ROOT, "target", "fmu", n + ".fmu")))


def pair(models, name="", plant_params=None, names=("DobsccAcc", "AccVehicle")):
    cn, pn = names
    c = Inst(models[cn], start(models[cn], name="c" + name))
    p = Inst(models[pn], start(models[pn], name="p" + name, params=plant_params))
    return c, p


def free(*insts):
    for i in insts:
        i.slave.terminate()
        i.slave.freeInstance()


@pytest.mark.parametrize("name", MODELS)
def test_wrong_guid_returns_null_with_a_logged_reason(models, name):
    log = Log()
    s = models[name].slave(guid="{00000000-0000-0000-0000-000000000000}")
    with pytest.raises(Exception, match="Failed to instantiate"):
        s.instantiate(callbacks=log.callbacks)
    assert "GUID" in log.text(), log.messages
    s.freeLibrary()


@pytest.mark.parametrize("name", MODELS)
def test_calls_in_the_wrong_state_return_error(models, name):
    m = models[name]
    h = default_step(m)
    log = Log()
    wrong = [
        lambda s: s.doStep(0.0, h),                        # Instantiated
        lambda s: s.exitInitializationMode(),              # Instantiated
        lambda s: s.terminate(),                           # Instantiated
        lambda s: s.getReal(m.vr(m.md.modelVariables[0].name)),  # Instantiated: no reads yet
    ]
    for call in wrong:
        s = m.slave()
        s.instantiate(callbacks=log.callbacks)
        assert fails(call, s)
        s.freeInstance()
    assert "illegal call sequence" in log.text()
    # After initialization: setup/enter again are illegal, and so is stepping past the stop time.
    s = start(m, log, stop_time=2 * h)
    assert fails(s.setupExperiment, startTime=0.0)
    s2 = start(m, log, stop_time=2 * h)
    assert fails(s2.enterInitializationMode)
    s3 = start(m, log, stop_time=2 * h)
    s3.doStep(0.0, h)
    s3.doStep(h, h)
    assert fails(s3.doStep, 2 * h, h)
    assert "stop time" in log.text()
    for x in (s, s2, s3):
        x.freeInstance()


@pytest.mark.parametrize("name", MODELS)
def test_nan_and_infinite_values_are_refused_for_every_real_variable(models, name):
    """Every Real input and parameter of every model, before and after initialization: NaN and
    +-inf give fmi2Error with a message naming the variable, and nothing else changes."""
    m = models[name]
    settable = [v for v in m.md.modelVariables
                if v.type == "Real" and v.causality in ("input", "parameter")]
    for var in settable:
        for value in (float("nan"), float("inf"), float("-inf")):
            log = Log()
            s = m.slave()
            s.instantiate(callbacks=log.callbacks)
            assert fails(s.setReal, [var.valueReference], [value]), (var.name, value)
            assert f"'{var.name}'" in log.text() and "not finite" in log.text(), log.messages
            s.freeInstance()
    inputs = [v for v in settable if v.causality == "input"]
    log = Log()
    s = start(m, log)
    for var in inputs:
        assert fails(s.setReal, [var.valueReference], [float("nan")]), var.name
        s.reset()
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
    outs = [v.valueReference for v in m.md.modelVariables if v.causality == "output" and v.type == "Real"]
    assert all(math.isfinite(x) for x in s.getReal(outs))
    s.freeInstance()


def test_nan_inputs_and_bad_parameters_return_error_with_a_message(models):
    m = models["DobsccAcc"]
    cases = [
        ("v", float("nan"), "not finite"),
        ("z", float("inf"), "not finite"),
        ("m", -5.0, "outside"),
        ("T_s", 0.0, "T_s"),
    ]
    for name, value, needle in cases:
        log = Log()
        s = m.slave()
        s.instantiate(callbacks=log.callbacks)
        assert fails(s.setReal, m.vr(name), [value]), name
        assert needle in log.text(), (name, log.messages)
        s.freeInstance()
    # Inconsistent parameters are refused when leaving Initialization Mode.
    log = Log()
    s = m.slave()
    s.instantiate(callbacks=log.callbacks)
    s.setReal(m.vr("beta_c"), [25.0])
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    assert fails(s.exitInitializationMode)
    assert "2 beta_e > beta_c" in log.text()
    s.freeInstance()
    # Unknown value references and wrong types.
    log = Log()
    s = start(m, log)
    assert fails(s.getReal, [10_000])
    s.freeInstance()
    s = start(m, log)
    assert fails(s.getReal, m.vr("mode"))
    s.freeInstance()
    s = start(m, log)
    assert fails(s.setInteger, m.vr("mode"), [9])
    s.freeInstance()
    assert "unknown value reference" in log.text() and "not of type" in log.text()


def test_vehicle_refuses_bad_values(models):
    m = models["AccVehicle"]
    log = Log()
    s = start(m, log)
    assert fails(s.setReal, m.vr("u"), [float("nan")])
    s.freeInstance()
    s = m.slave()
    s.instantiate(callbacks=log.callbacks)
    assert fails(s.setReal, m.vr("max_substep"), [0.0])
    s.freeInstance()
    assert "not finite" in log.text() and "max_substep" in log.text()


def test_step_longer_than_T_s_is_refused(models):
    log = Log()
    s = start(models["DobsccAcc"], log)
    assert fails(s.doStep, 0.0, 0.02)
    assert "exceeds T_s" in log.text()
    s.freeInstance()


@pytest.mark.parametrize("names", PAIRS)
def test_two_instances_stepped_alternately_match_each_run_alone(models, names):
    # The second pair has another disturbance, so any state shared between instances would show.
    amp = float(models[names[1]].vars["dist_amp"].start)
    # (A plant whose default disturbance is 0 gets one.)
    other = {"dist_amp": 0.6 * amp if amp else 50.0, "dist_phase": 0.5}
    alone = [pair(models, "a", names=names), pair(models, "b", other, names=names)]
    alone_a, _ = closed_loop(alone[0], 300)
    alone_b, _ = closed_loop(alone[1], 300)
    free(*alone[0], *alone[1])
    a = pair(models, "A", names=names)
    b = pair(models, "B", other, names=names)
    trace_a, trace_b, ta, tb = [], [], 0.0, 0.0
    for _ in range(300):
        r, ta = closed_loop(a, 1, ta)
        trace_a += r
        r, tb = closed_loop(b, 1, tb)
        trace_b += r
    assert trace_a == alone_a
    assert trace_b == alone_b
    assert trace_a != trace_b
    free(*a, *b)


@pytest.mark.parametrize("names", PAIRS)
def test_state_saved_halfway_resumes_bit_identically_here_and_in_another_process(models, names, tmp_path):
    ref = pair(models, "ref", names=names)
    full, _ = closed_loop(ref, 1000)
    free(*ref)
    src = pair(models, "src", names=names)
    first, t = closed_loop(src, 500)
    blobs = [i.slave.serializeFMUstate(i.slave.getFMUstate()) for i in src]
    free(*src)
    # Same process, new instances.
    dst = pair(models, "dst", names=names)
    for inst, blob in zip(dst, blobs):
        inst.slave.setFMUstate(inst.slave.deSerializeFMUstate(blob))
    second, _ = closed_loop(dst, 500, t)
    free(*dst)
    assert first + second == full
    # Another process.
    for i, blob in enumerate(blobs):
        (tmp_path / f"state{i}.bin").write_bytes(bytes(blob))
    script = os.path.join(os.path.dirname(__file__), "resume_in_process.py")
    out = subprocess.run([sys.executable, script, os.path.dirname(models[names[0]].path), str(tmp_path), repr(t),
                          *names],
                         capture_output=True, text=True, check=True)
    resumed = [tuple(float(x) for x in line.split()) for line in out.stdout.split("\n") if line.strip()]
    assert resumed == [tuple(r) for r in second]


@pytest.mark.parametrize("name", MODELS)
def test_truncated_corrupted_or_foreign_state_is_refused(models, name):
    m = models[name]
    other = models[[x for x in MODELS if x != name][0]]
    s = start(m)
    blob = bytes(s.serializeFMUstate(s.getFMUstate()))
    so = start(other)
    foreign = bytes(so.serializeFMUstate(so.getFMUstate()))
    so.freeInstance()
    corrupted = bytearray(blob)
    corrupted[len(blob) // 2] ^= 0x40
    for bad, needle in [(blob[:-9], "length"), (blob[:10], "short"), (bytes(corrupted), "corrupted"),
                        (foreign, "another model"), (b"\x00" * 64, "magic"), (b"", "short")]:
        log = Log()
        t = start(m, log)
        assert fails(t.deSerializeFMUstate, bad)
        assert needle in log.text() or "checksum" in log.text(), (needle, log.messages)
        t.freeInstance()
    s.freeInstance()


@pytest.mark.parametrize("names", PAIRS)
def test_reset_then_second_run_equals_the_first(models, names):
    c, p = pair(models, "r", names=names)
    first, _ = closed_loop((c, p), 300)
    for inst in (c, p):
        inst.slave.reset()
        inst.slave.setupExperiment(startTime=0.0)
        inst.slave.enterInitializationMode()
        inst.slave.exitInitializationMode()
    second, _ = closed_loop((c, p), 300)
    assert first == second
    free(c, p)


def test_two_hundred_load_instantiate_free_cycles(fmu_dir):
    import resource
    rss = []
    for i in range(200):
        m = Model(fmu_path(fmu_dir, MODELS[i % len(MODELS)]))
        s = start(m)
        s.doStep(0.0, default_step(m))
        s.terminate()
        s.freeInstance()
        m.close()
        if i in (20, 199):
            rss.append(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
    assert rss[1] - rss[0] < 50_000, f"max RSS grew by {rss[1] - rss[0]} kB over 180 cycles"


@pytest.mark.parametrize("name", MODELS)
def test_random_call_sequences_never_crash(models, name):
    """Thousands of seeded random calls with random values and value references: every call
    returns a status (no crash, no hang); after fmi2Error the instance is reset."""
    m = models[name]
    T = default_step(m)
    rng = random.Random(20261213)
    values = [0.0, -1.0, 1e300, -1e300, float("nan"), float("inf"), 0.01, 5.0, 20.0, 1e-12]
    n_vars = len(m.md.modelVariables)
    calls = 0
    s = m.slave()
    s.instantiate(callbacks=Log().callbacks)
    ops = ["setReal", "setInteger", "getReal", "getInteger", "getBoolean", "doStep", "setup", "enter",
           "exit", "terminate", "reset", "getState", "setState", "serialize", "status"]
    saved = None
    t = 0.0
    statuses = {"ok": 0, "error": 0}
    for _ in range(4000):
        op = rng.choice(ops)
        started = time.perf_counter()
        vr = [rng.randrange(n_vars + 3) for _ in range(rng.randrange(1, 4))]
        try:
            if op == "setReal":
                s.setReal(vr, [rng.choice(values) for _ in vr])
            elif op == "setInteger":
                s.setInteger(vr, [rng.choice([0, 1, 2, 3, -1, 2**31 - 1]) for _ in vr])
            elif op == "getReal":
                s.getReal(vr)
            elif op == "getInteger":
                s.getInteger(vr)
            elif op == "getBoolean":
                s.getBoolean(vr)
            elif op == "doStep":
                h = rng.choice([T, T / 2, 2 * T, -T, 0.0, float("nan")])
                s.doStep(t, h)
                t += h
            elif op == "setup":
                s.setupExperiment(startTime=rng.choice([0.0, 1.0]), stopTime=rng.choice([None, 30.0]))
                t = 0.0
            elif op == "enter":
                s.enterInitializationMode()
            elif op == "exit":
                s.exitInitializationMode()
            elif op == "terminate":
                s.terminate()
            elif op == "reset":
                s.reset()
                t = 0.0
            elif op == "getState":
                saved = s.getFMUstate()
            elif op == "setState" and saved is not None:
                s.setFMUstate(saved)
            elif op == "serialize" and saved is not None:
                blob = bytes(s.serializeFMUstate(saved))
                s.setFMUstate(s.deSerializeFMUstate(blob[: rng.randrange(len(blob) + 1)]))
            elif op == "status":
                s.getRealStatus(2)
            statuses["ok"] += 1
            if op == "getReal":
                # fmi2OK means finite numbers, whatever came before.
                assert all(math.isfinite(x) for x in s.getReal(vr)), (op, vr)
        except FMICallException:
            statuses["error"] += 1
            if rng.random() < 0.5:
                s.reset()
                t = 0.0
        assert time.perf_counter() - started < 1.0, f"{op} took over 1 s"
    s.freeInstance()
    # The sequence reached both outcomes often (a generator stuck in one state tests little).
    assert statuses["ok"] > 500 and statuses["error"] > 500, statuses


def test_tunable_parameter_changes_between_steps_and_fixed_one_is_refused(models):
    m = models["DobsccAcc"]
    log = Log()
    c = Inst(m, start(m, log))
    p = Inst(models["AccVehicle"], start(models["AccVehicle"]))
    _, t = closed_loop((c, p), 200)  # 2 s: cruising, CBF inactive
    v, z, v_l = p.slave.getReal(p.model.vr("v", "z", "v_l"))
    c.slave.setReal(m.vr("v", "z", "v_l"), [v, z, v_l])
    u_before = c.slave.getReal(m.vr("u"))[0]
    c.slave.setReal(m.vr("v_d"), [16.0])
    u_after = c.slave.getReal(m.vr("u"))[0]
    assert u_after < u_before - 100.0, (u_before, u_after)
    assert "tuned" in log.text()
    assert fails(c.slave.setReal, m.vr("beta_c"), [4.0])
    assert "fixed parameter 'beta_c'" in log.text()
    c.slave.freeInstance()
    free(p)


def test_debug_logging_categories_filter_messages(models):
    m = models["DobsccAcc"]
    log = Log()
    s = m.slave()
    s.instantiate(callbacks=log.callbacks, loggingOn=True)
    s.setDebugLogging(True, ["logStatusWarning"])
    log.messages.clear()
    s.setInteger(m.vr("mode"), [1])  # mode 1 at the paper's estimate: Theorem 1 fails
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()  # logs the failed precondition (warning) and an event
    cats = {c for _, c, _ in log.messages}
    assert cats == {"logStatusWarning"}, log.messages
    assert "not certified from its first sample" in log.text()
    s.freeInstance()
    quiet = Log()
    s = m.slave()
    s.instantiate(callbacks=quiet.callbacks, loggingOn=False)
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    assert quiet.messages == [], "logging off: no warnings or events"
    s.freeInstance()


def test_after_an_error_a_saved_state_restores_the_instance(models):
    """FMI 2.0 recovery: after fmi2Error, fmi2SetFMUstate of a state taken before continues."""
    m = models["DobsccAcc"]
    s = start(m, Log())
    s.setReal(m.vr("v", "z", "v_l"), [20.0, 100.0, 14.0])
    s.doStep(0.0, 0.01)
    saved = s.getFMUstate()
    s.setReal(m.vr("v", "z", "v_l"), [20.0, 99.9, 14.0])
    u_ref = s.getReal(m.vr("u"))[0]
    assert fails(s.doStep, 0.01, 0.5)  # refused: longer than T_s, the instance is in Error
    assert fails(s.doStep, 0.01, 0.01)
    s.setFMUstate(saved)
    s.setReal(m.vr("v", "z", "v_l"), [20.0, 99.9, 14.0])
    assert s.getReal(m.vr("u"))[0] == u_ref
    s.doStep(0.01, 0.01)
    s.freeFMUstate(saved)
    s.freeInstance()
