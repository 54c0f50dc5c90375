"""Small helpers over fmpy's FMU2Slave: log capture and named access."""

import os
import shutil
from ctypes import byref

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
from fmpy.fmi1 import calloc, free
from fmpy.logging import addLoggerProxy


# fmpy's native logger proxy keeps the last Python logger it was given in a global: a Log that
# was garbage-collected would leave it dangling for every later FMU in the process (seen as a
# segfault inside another FMU's logging). Every Log therefore lives as long as the process.
_ALIVE = []


class Log:
    """Collects (status, category, message) from the FMU's logger."""

    def __init__(self):
        _ALIVE.append(self)
        self.messages = []
        self.callbacks = fmi2CallbackFunctions()
        self._logger = fmi2CallbackLoggerTYPE(self._log)
        self.callbacks.logger = self._logger
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        addLoggerProxy(byref(self.callbacks))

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


def fmu_path(fmu_dir, name):
    return os.path.join(fmu_dir, name + ".fmu")


def fails(fn, *args, **kw):
    """True when the FMI call returns fmi2Error or worse (fmpy raises)."""
    try:
        fn(*args, **kw)
    except FMICallException:
        return True
    return False
