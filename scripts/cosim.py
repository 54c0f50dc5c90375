#!/usr/bin/env python3
"""Closed-loop co-simulation of a controller FMU and its plant FMU with fmpy's FMU2Slave or
FMU3Slave (DobsccAcc + AccVehicle by default, any registered model with --model NAME: `dobscc
models`; FMI 3.0 with --fmi 3, its samples as time events with --event-mode).

Per communication point t_k = k T: read the plant outputs, set the controller inputs, read the
controller output u (direct feedthrough: u_k from x(t_k)), set the plant input, step both FMUs
from t_k over T. With --event-mode the controller takes its sample in fmi3UpdateDiscreteStates
(Event Mode) and steps in Step Mode; --substeps K steps the plant K times per sample meanwhile.
Neither the controller nor the plant is re-implemented here.

    python3 scripts/cosim.py --mode dobscc-sampled --T 0.01 --stop 20 --set c_a=0.3 \
        --csv out/dobscc.csv --summary out/dobscc.json
    python3 scripts/cosim.py --model servo --stop 5
    python3 scripts/cosim.py --fmi 3 --event-mode --substeps 10

Every model but the ACC is wired by name (the controller's inputs are the plant outputs of the
same names, the plant's input u the controller's output u), with the columns read from the
model descriptions; the pairs come from the registry (`dobscc models`).
"""

import argparse
import csv
import functools
import json
import os
import shutil
import subprocess
import sys

try:
    from fmpy import extract, read_model_description
    from fmpy.fmi1 import FMICallException
    from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
    from fmpy.fmi3 import FMU3Slave
    from fmpy.fmi2 import fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE
    from fmpy.fmi1 import calloc, free
    from fmpy.logging import addLoggerProxy
except ImportError:  # started with a python that lacks fmpy: use the project's venv
    _venv = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), ".venv")
    _python = os.path.join(_venv, "bin", "python")
    if os.path.exists(_python) and os.path.abspath(sys.prefix) != os.path.abspath(_venv):
        os.execv(_python, [_python, *sys.argv])
    print("cosim: fmpy is not installed; run scripts/venv first (or ./scripts/demo)",
          file=sys.stderr)
    sys.exit(2)
from ctypes import byref  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FMU_DIR = os.path.join(ROOT, "target", "fmu")
FMU3_DIR = os.path.join(ROOT, "target", "fmu3")
MODES = {"scc": 0, "dobscc": 1, "dobscc-sampled": 2}
CLI = os.path.join(ROOT, "target", "release", "dobscc")


@functools.lru_cache(maxsize=None)
def pairs():
    """The registered models: name -> (controller FMU, plant FMU, default stop time), from
    `dobscc models` (built on first use)."""
    if not os.path.exists(CLI):
        subprocess.run(["cargo", "build", "--release", "--quiet", "--bin", "dobscc"], cwd=ROOT,
                       check=True)
    text = subprocess.run([CLI, "models"], check=True, capture_output=True, text=True).stdout
    out = {}
    for line in text.splitlines():
        name, controller, plant, stop = line.split("\t")
        out[name] = (controller, plant, float(stop))
    return out
# The paper's Section V as published: its barrier (30), the harmonic disturbance model, a lead
# at constant speed assumed to brake at most at 3 m/s^2 (mode 2 only).
PAPER = {"barrier": 0, "exo_bias": 0, "a_lead_max": 3.0}
PLANT_OUT = ["p", "v", "z", "v_l", "dtheta", "h", "h_min", "lead_changed"]
# The plant's outputs the controller measures (lead_changed: a cut-in in the last step).
MEASURED = ("v", "z", "v_l", "lead_changed")
CTRL_OUT = ["u", "u_bar", "d_hat", "h", "h_e", "V", "delta", "phi", "psi", "e_bound", "h_c"]
CTRL_INT = ["qp_status", "precondition_ok", "certified_set"]
# The same columns as `dobscc simulate --csv` (src/sim.rs CSV_HEADER).
COLUMNS = ["t", "p", "v", "z", "v_l", "dtheta", "u", "u_bar", "d_hat", "h", "h_min", "h_e",
           "V", "delta", "phi", "psi", "e_bound", "qp_status", "certified"]

# fmpy's logger proxy keeps one Python logger in a global (the last one registered), so every
# FMU of this process shares one Messages, created once and kept alive.
_MESSAGES = []


class FmuError(Exception):
    """An FMU refused a call; the message is the FMU's own (from its logger)."""


def time_value(t):
    """A time as results write it: rounded to the nanosecond (as src/sim.rs time_text)."""
    return round(t, 9)


def logger_callbacks(log):
    """fmi2CallbackFunctions whose logger calls `log(env, name, status, category, message)`,
    with fmpy's allocator and its logger proxy (which formats the message); keep both returned
    objects alive as long as any FMU uses them."""
    callbacks = fmi2CallbackFunctions()
    logger = fmi2CallbackLoggerTYPE(log)
    callbacks.logger = logger
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    addLoggerProxy(byref(callbacks))
    return callbacks, logger


class Messages:
    """The FMU's log, kept to turn a failed call into one line naming the FMU and the reason."""

    def __init__(self):
        self.errors = []
        self.callbacks, self._logger = logger_callbacks(self._log)

    @staticmethod
    def shared():
        if not _MESSAGES:
            _MESSAGES.append(Messages())
        return _MESSAGES[0]

    def _log(self, env, name, status, category, message):
        if status >= 3:
            self.errors.append(message.decode(errors="replace"))

    def log3(self, env, status, category, message):
        """The FMI 3.0 logger (no instance name argument: the message carries it)."""
        if status >= 3:
            self.errors.append(message.decode(errors="replace"))


class Fmu:
    """One FMU instance (FMI 2.0 or 3.0, read from its model description) with variables
    addressed by name."""

    def __init__(self, path, name):
        self.md = read_model_description(path)
        self.dir = extract(path)
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.fmi3 = self.md.fmiVersion.startswith("3")
        token = self.md.instantiationToken if self.fmi3 else self.md.guid
        cls = FMU3Slave if self.fmi3 else FMU2Slave
        self.slave = cls(guid=token, unzipDirectory=self.dir,
                         modelIdentifier=self.md.coSimulation.modelIdentifier,
                         instanceName=name)
        self.initialized = False
        self.event_mode = False
        self.messages = Messages.shared()

    def instantiate(self, event_mode=False, early_return=False):
        if self.fmi3:
            self.event_mode = event_mode
            self.slave.instantiate(eventModeUsed=event_mode, earlyReturnAllowed=early_return,
                                   logMessage=self.messages.log3)
        else:
            self.slave.instantiate(callbacks=self.messages.callbacks)

    def call(self, fn, *args):
        seen = len(self.messages.errors)
        try:
            return fn(*args)
        except FMICallException as e:
            new = self.messages.errors[seen:]
            raise FmuError(new[-1] if new else f"{self.md.modelName}: {e}") from None

    def has(self, name):
        return name in self.vars

    def set(self, name, value):
        v = self.vars[name]
        if v.type in ("Integer", "Int32"):
            if float(value) != int(float(value)):
                raise ValueError(f"{self.md.modelName}: {name} is an Integer, got {value}")
            self.set_ints([name], [int(float(value))])
        else:
            self.set_reals([name], [float(value)])

    def _vrs(self, names):
        return [self.vars[n].valueReference for n in names]

    def set_reals(self, names, values):
        fn = self.slave.setFloat64 if self.fmi3 else self.slave.setReal
        self.call(fn, self._vrs(names), list(values))

    def set_ints(self, names, values):
        fn = self.slave.setInt32 if self.fmi3 else self.slave.setInteger
        self.call(fn, self._vrs(names), list(values))

    def get_reals(self, names):
        return self.call(self.slave.getFloat64 if self.fmi3 else self.slave.getReal,
                         self._vrs(names))

    def get_ints(self, names):
        return self.call(self.slave.getInt32 if self.fmi3 else self.slave.getInteger,
                         self._vrs(names))

    def enter_initialization(self, start, stop):
        if self.fmi3:
            self.call(lambda: self.slave.enterInitializationMode(startTime=start, stopTime=stop))
        else:
            self.call(lambda: self.slave.setupExperiment(startTime=start, stopTime=stop))
            self.call(self.slave.enterInitializationMode)

    def exit_initialization(self):
        self.call(self.slave.exitInitializationMode)
        self.initialized = True

    def update_discrete_states(self):
        """Event Mode: the FMU's time event now (a controller's sample); returns its next event
        time (None when it has none)."""
        r = self.call(self.slave.updateDiscreteStates)
        return r[5] if r[4] else None

    def do_step(self, t, h):
        """One communication step; in event mode from Event Mode (through Step Mode back to
        Event Mode when the step reached an event). Returns (event, last successful time)."""
        if not self.fmi3:
            self.call(self.slave.doStep, t, h)
            return False, t + h
        if self.event_mode:
            self.call(self.slave.enterStepMode)
        event, _terminate, _early, last = self.call(self.slave.doStep, t, h)
        if self.event_mode and event:
            self.call(self.slave.enterEventMode)
        return event, last

    def close(self):
        try:
            if self.initialized:
                self.slave.terminate()
        except FMICallException:
            pass  # an instance in the Error state cannot terminate; freeing it is enough
        if self.slave.component is not None:
            self.slave.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


def split_overrides(overrides, ctrl, plant):
    """NAME=VALUE with NAME bare (both FMUs that have it), ctrl.NAME or veh.NAME."""
    out = {"ctrl": {}, "veh": {}}
    for name, value in overrides.items():
        scope, _, bare = name.partition(".")
        if bare and scope in out:
            target = ctrl if scope == "ctrl" else plant
            if not target.has(bare):
                raise KeyError(f"{target.md.modelName} has no variable '{bare}'; its variables: "
                               + ", ".join(target.vars))
            out[scope][bare] = value
            continue
        if not (ctrl.has(name) or plant.has(name)):
            names = list(ctrl.vars) + [n for n in plant.vars if n not in ctrl.vars]
            raise KeyError(f"no FMU variable '{name}'; variables: " + ", ".join(names))
        if ctrl.has(name):
            out["ctrl"][name] = value
        if plant.has(name):
            out["veh"][name] = value
    return out


def start_pair(ctrl, plant, mode, T, stop, sets, event_mode=False):
    """Instantiates both FMUs (the controller in event mode if asked), sets the mode, the period
    T and the overrides, and initializes them for a run of `stop` seconds; returns the number of
    steps of T."""
    if event_mode and not ctrl.fmi3:
        raise ValueError("--event-mode needs the FMI 3.0 FMUs (--fmi 3)")
    ctrl.instantiate(event_mode=event_mode)
    plant.instantiate()
    ctrl.set("mode", MODES[mode] if mode in MODES else int(mode))
    ctrl.set("T_s", T)
    for fmu, key in ((ctrl, "ctrl"), (plant, "veh")):
        for name, value in sets[key].items():
            fmu.set(name, value)
    steps = int(round(stop / T))
    for f in (ctrl, plant):
        f.enter_initialization(0.0, steps * T + T)
    for f in (ctrl, plant):
        f.exit_initialization()
    return steps


def sample(ctrl, names, values):
    """The controller's sample from the measurements: set them, then (event mode) the time
    event that takes it; the outputs read next are the sample's."""
    ctrl.set_reals(names, values)
    if ctrl.event_mode:
        ctrl.update_discrete_states()


def step_plant(plant, t, h, substeps):
    """The plant over [t, t + h] in `substeps` equal communication steps."""
    for j in range(substeps):
        plant.do_step(t + j * h / substeps, h / substeps)


def run(mode="dobscc-sampled", T=0.01, stop=20.0, overrides=None, fmu_dir=FMU_DIR,
        step_sizes=None, event_mode=False, substeps=1):
    """Runs the closed loop; returns (rows, summary). `step_sizes` (each <= T, as a master with
    variable steps takes them) replaces the constant communication step T; `event_mode` (FMI
    3.0) samples the controller at its time events, `substeps` steps the plant that many times
    per sample."""
    overrides = dict(overrides or {})
    if not T > 0:
        raise ValueError(f"the communication step (--T, or the controller's T_s) = {T} s must be > 0")
    if not stop > 0:
        raise ValueError(f"--stop {stop} must be > 0")
    if stop < T:
        raise ValueError(f"--stop {stop} is shorter than one step --T {T}")
    for key in ("T_s", "ctrl.T_s"):
        if key in overrides and float(overrides[key]) != T:
            raise ValueError(f"--set {key}={overrides[key]} conflicts with --T {T}: the "
                             f"controller's period is the communication step, set --T instead")
    ctrl = Fmu(os.path.join(fmu_dir, "DobsccAcc.fmu"), "controller")
    plant = Fmu(os.path.join(fmu_dir, "AccVehicle.fmu"), "vehicle")
    try:
        sets = split_overrides(overrides, ctrl, plant)
        if event_mode and step_sizes is not None:
            raise ValueError("in event mode the communication steps are the controller's samples")
        steps = start_pair(ctrl, plant, mode, T, stop, sets, event_mode)
        rows = []
        x = dict(zip(PLANT_OUT, plant.get_reals(PLANT_OUT)))
        t = 0.0
        for h in (step_sizes if step_sizes is not None else [T] * steps):
            sample(ctrl, MEASURED, [x[n] for n in MEASURED])
            c = dict(zip(CTRL_OUT, ctrl.get_reals(CTRL_OUT)))
            c.update(zip(CTRL_INT, ctrl.get_ints(CTRL_INT)))
            plant.set("u", c["u"])
            ctrl.do_step(t, h)
            step_plant(plant, t, h, substeps)
            nxt = dict(zip(PLANT_OUT, plant.get_reals(PLANT_OUT)))
            row = {"t": time_value(t), **{n: x[n] for n in ("p", "v", "z", "v_l", "dtheta", "h")},
                   **c, "h": x["h"], "h_min": nxt["h_min"], "certified": c["precondition_ok"]}
            rows.append(row)
            x = nxt
            t += h  # the FMUs end each step at exactly t + h
        u_bounds = [r["u"] for r in rows]
        worst = min(rows, key=lambda r: r["h_min"])
        summary = {
            "mode": mode, "T_s": T, "t_end": stop,
            "min_h": worst["h_min"], "t_min_h": worst["t"],
            "final_v": x["v"], "final_z": x["z"],
            "u_min": min(u_bounds), "u_max": max(u_bounds),
            "qp_infeasible_steps": sum(r["qp_status"] for r in rows),
            "h0": rows[0]["h"],
            "he0": rows[0]["h_e"],
            # Certified from the first sample: every sample was.
            "certified": all(r["precondition_ok"] for r in rows),
            "e_bound_violations": sum(abs(r["dtheta"] - r["d_hat"]) > r["e_bound"] * (1 + 1e-9) + 1e-9
                                      for r in rows),
            "max_abs_e_after_2s": max(abs(r["dtheta"] - r["d_hat"]) for r in rows if r["t"] >= 2.0)
            if stop > 2.0 else None,
        }
        return rows, summary
    finally:
        ctrl.close()
        plant.close()


def run_pair(model, mode="dobscc-sampled", T=None, stop=None, overrides=None, fmu_dir=FMU_DIR,
             event_mode=False, substeps=1, pair=None):
    """Any controller/plant pair wired by name; returns (columns, rows, summary): a registered
    model, or `pair` = (controller, plant), the model names of two FMUs in `fmu_dir` (a crate
    of your own: docs/own-model.md). T defaults to the controller's T_s, stop to the model's
    default run length (the controller's default experiment for a pair); `event_mode` and
    `substeps` as in `run`."""
    if pair is None:
        ctrl_name, plant_name, default_stop = pairs()[model]
    else:
        (ctrl_name, plant_name), default_stop = pair, None
    ctrl = Fmu(os.path.join(fmu_dir, ctrl_name + ".fmu"), "controller")
    plant = Fmu(os.path.join(fmu_dir, plant_name + ".fmu"), "plant")
    overrides = dict(overrides or {})
    try:
        T = float(ctrl.vars["T_s"].start) if T is None else T
        if default_stop is None:
            experiment = ctrl.md.defaultExperiment
            default_stop = float(experiment.stopTime) if experiment and experiment.stopTime else 10.0
        stop = default_stop if stop is None else stop
        if not (T > 0 and stop >= T):
            raise ValueError(f"--T {T} must be > 0 and --stop {stop} at least one step")
        for key in ("T_s", "ctrl.T_s"):
            if key in overrides and float(overrides[key]) != T:
                raise ValueError(f"--set {key}={overrides[key]} conflicts with --T {T}: the "
                                 f"controller's period is the communication step, set --T instead")
        sets = split_overrides({k.replace("plant.", "veh.", 1): v for k, v in overrides.items()},
                               ctrl, plant)
        measured = [v.name for v in ctrl.md.modelVariables if v.causality == "input"]
        outputs = {f: [v for v in f.md.modelVariables if v.causality == "output"] for f in (ctrl, plant)}
        reals = {f: [v.name for v in outputs[f] if v.type in ("Real", "Float64")]
                 for f in (ctrl, plant)}
        ints = [v.name for v in outputs[ctrl] if v.type in ("Integer", "Int32")]
        missing = [n for n in measured if n not in reals[plant]]
        if missing:
            raise KeyError(f"{plant_name} has no output {missing[0]!r} for {ctrl_name}")
        steps = start_pair(ctrl, plant, mode, T, stop, sets, event_mode)
        ctrl_cols = [n if n not in reals[plant] else "ctrl_" + n for n in reals[ctrl] + ints]
        columns = ["t", *reals[plant], *ctrl_cols]
        rows, t = [], 0.0
        y = dict(zip(reals[plant], plant.get_reals(reals[plant])))
        lo, hi = dict(y), dict(y)
        for _ in range(steps):
            sample(ctrl, measured, [y[n] for n in measured])
            c = list(ctrl.get_reals(reals[ctrl])) + list(ctrl.get_ints(ints))
            plant.set("u", c[reals[ctrl].index("u")])
            ctrl.do_step(t, T)
            step_plant(plant, t, T, substeps)
            rows.append(dict(zip(columns, [time_value(t), *y.values(), *c])))
            y = dict(zip(reals[plant], plant.get_reals(reals[plant])))
            for n, v in y.items():
                lo[n], hi[n] = min(lo[n], v), max(hi[n], v)
            t += T
        h_col = "h" if "h" not in reals[plant] else "ctrl_h"
        summary = {
            "model": model if pair is None else f"{ctrl_name},{plant_name}",
            "mode": mode, "T_s": T, "t_end": stop,
            # Certified at every sample (the run-level flag).
            "certified": all(r["precondition_ok"] for r in rows),
            "certified_samples": sum(r["precondition_ok"] for r in rows),
            "samples": len(rows),
            "qp_infeasible_steps": sum(r["qp_status"] for r in rows),
            # h at the samples, and between them: the plant's lowest h over each step at its
            # integrator's sub-steps (its h_min output).
            "min_h_at_samples": min(r[h_col] for r in rows),
            "min_h": min(min(r[h_col] for r in rows), lo["h_min"]) if "h_min" in lo
            else min(r[h_col] for r in rows),
            "final": y, "min": lo, "max": hi,
        }
        return columns, rows, summary
    finally:
        ctrl.close()
        plant.close()


def write_csv(rows, path, columns=COLUMNS):
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: repr(v) if isinstance(v, float) else v for k, v in r.items()})


def parse_set(items):
    out = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not sep:
            raise SystemExit(f"--set expects NAME=VALUE, got '{item}'")
        try:
            out[name] = float(value)
        except ValueError:
            raise SystemExit(f"--set {name}: '{value}' is not a number")
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default="acc",
                    help="a registered model (`dobscc models`: acc, servo, dc_motor, ...)")
    ap.add_argument("--mode", default="dobscc-sampled", choices=sorted(MODES))
    ap.add_argument("--T", type=float, default=None,
                    help="communication step = controller T_s (s; default the controller's T_s)")
    ap.add_argument("--stop", type=float, default=None,
                    help="stop time (s; the model's default run length)")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="FMI variable override (bare, ctrl.NAME, veh.NAME or plant.NAME)")
    ap.add_argument("--paper", action="store_true",
                    help="the paper's Section V as published (barrier 0, harmonic model)")
    ap.add_argument("--fmi", choices=("2", "3"), default="2",
                    help="FMI version of the FMUs (2: target/fmu, 3: target/fmu3)")
    ap.add_argument("--event-mode", action="store_true",
                    help="FMI 3.0: the controller's samples as time events (Event Mode)")
    ap.add_argument("--substeps", type=int, default=1,
                    help="plant communication steps per controller sample (default 1)")
    ap.add_argument("--fmu-dir", default=None,
                    help="where the FMUs are (default target/fmu, or target/fmu3 with --fmi 3)")
    ap.add_argument("--pair", metavar="CONTROLLER,PLANT",
                    help="two FMUs of --fmu-dir by model name (a crate of your own), in place of "
                         "--model: e.g. ThermalController,ThermalPlant")
    ap.add_argument("--csv", help="CSV of every communication point")
    ap.add_argument("--summary", help="JSON summary")
    a = ap.parse_args(argv)
    if a.fmu_dir is None:
        a.fmu_dir = FMU3_DIR if a.fmi == "3" else FMU_DIR
    if a.substeps < 1:
        print(f"cosim: --substeps {a.substeps} must be at least 1", file=sys.stderr)
        return 2
    pair = None
    if a.pair is not None:
        pair = tuple(n.strip() for n in a.pair.split(","))
        if len(pair) != 2 or not all(pair):
            print(f"cosim: --pair expects CONTROLLER,PLANT, got '{a.pair}'", file=sys.stderr)
            return 2
    elif a.model not in pairs():
        print(f"cosim: unknown model '{a.model}' ({', '.join(pairs())}); a crate of your own: "
              "--fmu-dir DIR --pair CONTROLLER,PLANT", file=sys.stderr)
        return 2
    try:
        if pair is not None or a.model != "acc":
            if a.paper:
                raise ValueError("--paper applies to the ACC only")
            columns, rows, summary = run_pair(a.model, a.mode, a.T, a.stop, parse_set(a.set),
                                              a.fmu_dir, a.event_mode, a.substeps, pair)
        else:
            columns = COLUMNS
            overrides = {**(PAPER if a.paper else {}), **parse_set(a.set)}
            period = a.T
            if period is None:
                # No --T: the controller's T_s (set or default) is the communication step.
                given = [overrides[k] for k in ("T_s", "ctrl.T_s") if k in overrides]
                period = float(given[-1]) if given else 0.01
            rows, summary = run(a.mode, period, 20.0 if a.stop is None else a.stop, overrides,
                                a.fmu_dir, event_mode=a.event_mode, substeps=a.substeps)
    except FileNotFoundError as e:
        print(f"cosim: {e.filename} does not exist: build the FMUs with scripts/build-fmu",
              file=sys.stderr)
        return 2
    except (KeyError, ValueError, FmuError) as e:
        print(f"cosim: {e.args[0] if e.args else e}", file=sys.stderr)
        return 2
    if a.csv:
        write_csv(rows, a.csv, columns)
    if a.summary:
        with open(a.summary, "w") as f:
            json.dump(summary, f, indent=2)
    print(json.dumps(summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())
