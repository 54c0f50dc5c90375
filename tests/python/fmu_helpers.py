"""Small helpers over fmpy's FMU2Slave: log capture and named access."""

import os
import shutil
import sys

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
from cosim import logger_callbacks  # noqa: E402


# fmpy's native logger proxy keeps the last Python logger it was given in a global: a Log that
# was garbage-collected would leave it dangling for every later FMU in the process (seen as a
# segfault inside another FMU's logging). Every Log therefore lives as long as the process.
_ALIVE = []


class Log:
    """Collects (status, category, message) from the FMU's logger."""

    def __init__(self):
        _ALIVE.append(self)
        self.messages = []
        self.callbacks, self._logger = logger_callbacks(self._log)

    def _log(self, env, name, status, category, message):
        self.messages.append((status, (category or b"").decode(), message.decode()))

    def text(self):
        return "\n".join(m for _, _, m in self.messages)


class Model:
    """An unzipped FMU whose instances are addressed by variable name."""

    def __init__(self, path):
        self.path = path
        self.md = read_model_description(path)
        self.dir = extract(path)
        self.vars = {v.name: v for v in self.md.modelVariables}

    def slave(self, name="instance", guid=None):
        return FMU2Slave(guid=guid or self.md.guid, unzipDirectory=self.dir,
                         modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)

    def vr(self, *names):
        return [self.vars[n].valueReference for n in names]

    def close(self):
        shutil.rmtree(self.dir, ignore_errors=True)


def start(model, log=None, name="instance", params=None, start_time=0.0, stop_time=None):
    """Instantiate, set parameters, initialize; returns the slave in Step Complete."""
    s = model.slave(name)
    s.instantiate(callbacks=log.callbacks if log else None, loggingOn=log is not None)
    for n, v in (params or {}).items():
        var = model.vars[n]
        if var.type == "Integer":
            s.setInteger([var.valueReference], [int(v)])
        else:
            s.setReal([var.valueReference], [float(v)])
    s.setupExperiment(startTime=start_time, stopTime=stop_time)
    s.enterInitializationMode()
    s.exitInitializationMode()
    return s


ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def registered_models():
    """Every model the FMU library registers, from `fmu-files --list` (built if missing)."""
    import subprocess
    exe = os.path.join(ROOT, "target", "release", "fmu-files")
    if not os.path.exists(exe):
        subprocess.run(["cargo", "build", "--release", "--quiet", "-p", "dobscc-fmu", "--bin", "fmu-files"],
                       cwd=ROOT, check=True)
    return subprocess.run([exe, "--list"], check=True, capture_output=True, text=True).stdout.split()


REGISTERED = registered_models()


def default_step(model):
    """The model's DefaultExperiment step (T_s for a controller)."""
    return float(model.md.defaultExperiment.stepSize)


def set_inputs_to_start(model, slave, skip=()):
    """Every Real input at its start value (a plant's u, a controller's measurements)."""
    for v in model.md.modelVariables:
        if v.causality == "input" and v.name not in skip:
            slave.setReal([v.valueReference], [float(v.start)])


def fmu_path(fmu_dir, name):
    return os.path.join(fmu_dir, name + ".fmu")


def fails(fn, *args, **kw):
    """True when the FMI call returns fmi2Error or worse (fmpy raises)."""
    try:
        fn(*args, **kw)
    except FMICallException:
        return True
    return False


def inputs_of(model):
    return [v.name for v in model.md.modelVariables if v.causality == "input"]


def outputs_of(model):
    return [v.name for v in model.md.modelVariables if v.causality == "output" and v.type == "Real"]


def controller_plant_pairs(names, load):
    """(controller, plant) names: a controller has a T_s parameter; its plant is the model whose
    outputs include every controller input and whose only input is u."""
    models = {n: load(n) for n in names}
    pairs = []
    for c, cm in models.items():
        if "T_s" not in cm.vars:
            continue
        for p, pm in models.items():
            if p != c and inputs_of(pm) == ["u"] and set(inputs_of(cm)) <= set(outputs_of(pm)):
                pairs.append((c, p))
    return pairs


def loop_step(cm, c, pm, p, t, T):
    """One communication step of a controller/plant pair, wired by name; returns
    (u, plant outputs...) read at t."""
    y = p.getReal(pm.vr(*outputs_of(pm)))
    named = dict(zip(outputs_of(pm), y))
    meas = inputs_of(cm)
    c.setReal(cm.vr(*meas), [named[n] for n in meas])
    u = c.getReal(cm.vr("u"))[0]
    p.setReal(pm.vr("u"), [u])
    c.doStep(t, T)
    p.doStep(t, T)
    return (u, *y)
