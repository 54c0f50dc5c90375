#!/usr/bin/env python3
"""The ACC closed loop in masters nobody here wrote: libcosim (libcosimpy), the fmucontainer
master (fmu-manipulation-toolbox) and fmpy's SSP runner, next to the fmpy loop of cosim.py.

    python3 scripts/masters.py            # prints the README's masters table

Each runner returns a summary dict: min_h (min of the plant's h_min over all steps), final_v,
final_z, and the per-step trace (t, v, z, u, h_min) for comparisons.
"""

import os
import shutil
import subprocess
import sys
import tempfile
import zipfile

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cosim  # noqa: E402

ROOT = cosim.ROOT
FMU_DIR = cosim.FMU_DIR
NS = 1_000_000_000


def _summary(master, t, v, z, u, h_min, **extra):
    """`u` is what the master reads after the step ending at t: the input for the next step."""
    t, v, z, u, h_min = map(np.asarray, (t, v, z, u, h_min))
    return {"master": master, "min_h": float(h_min.min()), "final_v": float(v[-1]), "final_z": float(z[-1]),
            "u_min": float(u.min()), "u_max": float(u.max()),
            "trace": {"t": t, "v": v, "z": z, "u": u, "h_min": h_min}, **extra}


def run_fmpy(mode="dobscc-sampled", T=0.01, stop=20.0, latency=0, fmu_dir=FMU_DIR):
    """The reference loop (scripts/cosim.py): inputs set, then u read, at every point."""
    rows, s = cosim.run(mode, T, stop, {"latency_steps": latency}, fmu_dir=fmu_dir)
    # Trace sampled at the end of each step, like the Jacobi masters report it.
    t = [r["t"] + T for r in rows]
    nxt = rows[1:] + [None]
    v = [n["v"] if n else s["final_v"] for n in nxt]
    z = [n["z"] if n else s["final_z"] for n in nxt]
    u_next = [r["u"] for r in rows[1:]] + [rows[-1]["u"]]
    return _summary("fmpy (FMU2Slave loop)", t, v, z, u_next, [r["h_min"] for r in rows], latency=latency)


def run_libcosim(mode="dobscc-sampled", T=0.01, stop=20.0, latency=0, fmu_dir=FMU_DIR):
    """libcosim: fixed-step Jacobi master; times in integer nanoseconds; parameters set by value
    reference through its initial-value API."""
    from fmpy import read_model_description
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.ERROR)
    paths = {n: os.path.join(fmu_dir, n + ".fmu") for n in ("DobsccAcc", "AccVehicle")}
    vr = {n: {v.name: v.valueReference for v in read_model_description(p).modelVariables} for n, p in paths.items()}
    step_ns = int(round(T * NS))
    ex = CosimExecution.from_step_size(step_size=step_ns)
    ci = ex.add_local_slave(CosimLocalSlave(fmu_path=paths["DobsccAcc"], instance_name="controller"))
    pi = ex.add_local_slave(CosimLocalSlave(fmu_path=paths["AccVehicle"], instance_name="vehicle"))
    for name in ("v", "z", "v_l"):
        ex.connect_real_variables(pi, vr["AccVehicle"][name], ci, vr["DobsccAcc"][name])
    ex.connect_real_variables(ci, vr["DobsccAcc"]["u"], pi, vr["AccVehicle"]["u"])
    ex.integer_initial_value(ci, vr["DobsccAcc"]["mode"], cosim.MODES[mode])
    ex.integer_initial_value(ci, vr["DobsccAcc"]["latency_steps"], int(latency))
    ex.real_initial_value(ci, vr["DobsccAcc"]["T_s"], float(T))
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    pv = [vr["AccVehicle"][n] for n in ("v", "z", "h_min")]
    t, v, z, u, h_min = [], [], [], [], []
    steps = int(round(stop / T))
    for k in range(steps):
        if not ex.step():
            raise RuntimeError(f"libcosim step {k} failed")
        vv, zz, hh = obs.last_real_values(pi, pv)
        uu = obs.last_real_values(ci, [vr["DobsccAcc"]["u"]])[0]
        t.append((k + 1) * step_ns / NS)
        v.append(vv)
        z.append(zz)
        h_min.append(hh)
        u.append(uu)
    return _summary("libcosim 0.11 (libcosimpy 0.0.6)", t, v, z, u, h_min, latency=latency)


CONTAINER_CSV = """rule;from_fmu;from_port;to_fmu;to_port
FMU;AccVehicle.fmu;;;
FMU;DobsccAcc.fmu;;;
LINK;AccVehicle.fmu;v;DobsccAcc.fmu;v
LINK;AccVehicle.fmu;z;DobsccAcc.fmu;z
LINK;AccVehicle.fmu;v_l;DobsccAcc.fmu;v_l
LINK;DobsccAcc.fmu;u;AccVehicle.fmu;u
OUTPUT;AccVehicle.fmu;v;;v
OUTPUT;AccVehicle.fmu;z;;z
OUTPUT;AccVehicle.fmu;h_min;;h_min
OUTPUT;DobsccAcc.fmu;u;;u
OUTPUT;DobsccAcc.fmu;qp_status;;qp_status
START;DobsccAcc.fmu;latency_steps;{latency};
START;DobsccAcc.fmu;mode;{mode};
START;DobsccAcc.fmu;T_s;{T};
"""


def build_container(dest, mode="dobscc-sampled", T=0.01, latency=1, fmu_dir=FMU_DIR):
    """A container FMU of the closed loop built by fmucontainer; returns its path."""
    work = tempfile.mkdtemp(prefix="dobscc-container-")
    try:
        for n in ("DobsccAcc", "AccVehicle"):
            shutil.copy(os.path.join(fmu_dir, n + ".fmu"), work)
        with open(os.path.join(work, "AccClosedLoop.csv"), "w") as f:
            f.write(CONTAINER_CSV.format(latency=latency, mode=cosim.MODES[mode], T=T))
        exe = os.path.join(os.path.dirname(sys.executable), "fmucontainer")
        r = subprocess.run([exe, "-container", f"AccClosedLoop.csv:{T}", "-fmu-directory", work],
                           capture_output=True, text=True)
        built = os.path.join(work, "AccClosedLoop.fmu")
        if r.returncode != 0 or not os.path.exists(built):
            raise RuntimeError(f"fmucontainer failed:\n{r.stdout}\n{r.stderr}")
        os.makedirs(os.path.dirname(os.path.abspath(dest)), exist_ok=True)
        shutil.copy(built, dest)
        return dest
    finally:
        shutil.rmtree(work, ignore_errors=True)


def run_container(path, T=0.01, stop=20.0, latency=1):
    from fmpy import simulate_fmu
    # The container's own log (it reports "[ERROR] Solver configure" on every successful run) is
    # kept and shown only when the run fails.
    log = []

    def keep(component, instance, status, category, message):
        log.append(message.decode(errors="replace") if isinstance(message, bytes) else message)
    try:
        r = simulate_fmu(path, stop_time=stop, output_interval=T, logger=keep,
                         output=["v", "z", "h_min", "u", "qp_status"])
    except Exception as e:
        raise RuntimeError(f"the container run failed: {e}\n" + "\n".join(log)) from None
    r = r[1:]  # drop the initial point: h_min there is before any step
    return _summary("fmucontainer 2.0 (in fmpy)", r["time"], r["v"], r["z"], r["u"], r["h_min"], latency=latency)


def write_ssp(dest, mode="dobscc-sampled", T=0.01, latency=1, fmu_dir=FMU_DIR):
    """An SSP 1.0 archive of the closed loop: SystemStructure.ssd (components, connectors,
    connections, parameter values, OMSimulator's annotation choosing a weakly coupled system
    with a fixed-step master) and the two FMUs under resources/. OMSimulator's weakly coupled
    master is Jacobi, hence latency_steps = 1 by default."""
    from fmpy import read_model_description
    mds = {n: read_model_description(os.path.join(fmu_dir, n + ".fmu")) for n in ("AccVehicle", "DobsccAcc")}
    kinds = {"input": "input", "output": "output", "parameter": "parameter"}

    def connectors(md, names):
        out = []
        for v in md.modelVariables:
            if v.name in names:
                typ = "<ssc:Real/>" if v.type == "Real" else "<ssc:Integer/>"
                out.append(f'        <ssd:Connector name="{v.name}" kind="{kinds[v.causality]}">{typ}</ssd:Connector>')
        return "\n".join(out)

    params = {"mode": cosim.MODES[mode], "T_s": T, "latency_steps": latency}
    values = []
    for name, value in params.items():
        var = next(v for v in mds["DobsccAcc"].modelVariables if v.name == name)
        tag = f'<ssv:Real value="{float(value)!r}"/>' if var.type == "Real" else f'<ssv:Integer value="{int(value)}"/>'
        values.append(f'                <ssv:Parameter name="{name}">{tag}</ssv:Parameter>')
    values = "\n".join(values)
    ssd = f"""<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"
    xmlns:oms="https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"
    version="1.0" name="AccClosedLoop">
  <ssd:System name="AccClosedLoop" description="Adaptive cruise control: DobsccAcc controlling AccVehicle (paper Section V)">
    <ssd:Elements>
      <ssd:Component name="vehicle" type="application/x-fmu-sharedlibrary" source="resources/AccVehicle.fmu">
        <ssd:Connectors>
{connectors(mds["AccVehicle"], ["u", "v", "z", "v_l", "h", "h_min"])}
        </ssd:Connectors>
      </ssd:Component>
      <ssd:Component name="controller" type="application/x-fmu-sharedlibrary" source="resources/DobsccAcc.fmu">
        <ssd:Connectors>
{connectors(mds["DobsccAcc"], ["v", "z", "v_l", "u", "qp_status", "mode", "T_s", "latency_steps"])}
        </ssd:Connectors>
        <ssd:ParameterBindings>
          <ssd:ParameterBinding>
            <ssd:ParameterValues>
              <ssv:ParameterSet version="1.0" name="controller">
                <ssv:Parameters>
{values}
                </ssv:Parameters>
              </ssv:ParameterSet>
            </ssd:ParameterValues>
          </ssd:ParameterBinding>
        </ssd:ParameterBindings>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="vehicle" startConnector="v" endElement="controller" endConnector="v"/>
      <ssd:Connection startElement="vehicle" startConnector="z" endElement="controller" endConnector="z"/>
      <ssd:Connection startElement="vehicle" startConnector="v_l" endElement="controller" endConnector="v_l"/>
      <ssd:Connection startElement="controller" startConnector="u" endElement="vehicle" endConnector="u"/>
    </ssd:Connections>
    <ssd:Annotations>
      <ssc:Annotation type="org.openmodelica">
        <oms:Annotations>
          <oms:SimulationInformation>
            <oms:FixedStepMaster description="oms-ma" stepSize="{T!r}" absoluteTolerance="0.0001" relativeTolerance="0.0001"/>
          </oms:SimulationInformation>
        </oms:Annotations>
      </ssc:Annotation>
    </ssd:Annotations>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="20">
    <ssd:Annotations>
      <ssc:Annotation type="org.openmodelica">
        <oms:Annotations>
          <oms:SimulationInformation resultFile="AccClosedLoop_res.mat" loggingInterval="0" bufferSize="10" signalFilter="resultFile"/>
        </oms:Annotations>
      </ssc:Annotation>
    </ssd:Annotations>
  </ssd:DefaultExperiment>
</ssd:SystemStructureDescription>
"""
    os.makedirs(os.path.dirname(os.path.abspath(dest)), exist_ok=True)
    with zipfile.ZipFile(dest, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("SystemStructure.ssd", ssd)
        for n in ("AccVehicle", "DobsccAcc"):
            z.write(os.path.join(fmu_dir, n + ".fmu"), f"resources/{n}.fmu")
    return dest


def run_ssp(path, T=0.01, stop=20.0, latency=0):
    """fmpy's SSP runner. It ignores the SSD's ParameterBindings, so the controller's parameters
    are passed again as its parameter_set."""
    from types import SimpleNamespace as NS

    from fmpy.ssp.simulation import simulate_ssp
    params = NS(parameters=[NS(name="controller.latency_steps", value=latency), NS(name="controller.T_s", value=T)])
    r = simulate_ssp(path, stop_time=stop, step_size=T, parameter_set=params)[1:]
    return _summary("fmpy 0.3.32 SSP runner", r["time"], r["vehicle.v"], r["vehicle.z"], r["controller.u"],
                    r["vehicle.h_min"], latency=latency)


def main(argv=None):
    import argparse
    ap = argparse.ArgumentParser(description="Runs the closed loop in every master tried and prints the table.")
    ap.add_argument("--out", default=os.path.join(ROOT, "out"), help="where the container FMU and the SSP go")
    out = ap.parse_args(argv).out
    runs = [
        (run_fmpy(latency=0), "sets inputs, reads u, steps (Gauss-Seidel from plant to controller)", "nothing"),
        (run_libcosim(latency=0), "Jacobi, integer-ns time", "nothing (u arrives one step late, uncovered)"),
        (run_libcosim(latency=1), "Jacobi, integer-ns time", "`latency_steps = 1`"),
        (run_container(build_container(os.path.join(out, "AccClosedLoop.fmu"), latency=1)),
         "Jacobi container FMU, run by fmpy.simulate_fmu", "`latency_steps = 1`, `output_interval = 0.01`"),
        (run_ssp(write_ssp(os.path.join(out, "AccClosedLoop.ssp"), latency=1), latency=1),
         "per component: set inputs, step, get outputs", "`latency_steps = 1` passed as parameter_set"),
    ]
    print("| master | coupling | what it needed | latency_steps | min h between samples (m) | final v (m/s) | final z (m) |")
    print("|---|---|---|---|---|---|---|")
    for s, coupling, needed in runs:
        print(f"| {s['master']} | {coupling} | {needed} | {s['latency']} | {s['min_h']:+.4f} | {s['final_v']:.3f} | {s['final_z']:.2f} |")


if __name__ == "__main__":
    main()
