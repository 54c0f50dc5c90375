#!/usr/bin/env python3
"""Drives the `dobscc` vehicles of any SUMO scenario with the controller FMUs (run through
scripts/sumo-loop, which makes its venv).

Every vehicle of the vType `dobscc` (or --vtype) is taken over when it departs: one controller
FMU (DobsccAcc, or DobsccAccLag with --model acc_lag) and one vehicle FMU of ours (AccVehicle,
AccVehicleLag) integrate its longitudinal motion; SUMO keeps routing, the other vehicles, their
lane changes and the traffic. Per SUMO step [t_k, t_k + dt]:

1. the gap to each dobscc vehicle's leader (any vehicle, a dobscc one included) is read from
   SUMO at t_k, where every dobscc vehicle stands at its exact position;
2. SUMO steps; a SUMO leader's motion inside the step is what its update rule did (ballistic:
   constant acceleration, a stop inside the step included; Euler: the new speed over the whole
   step), reconstructed from its odometer and speeds at both ends;
3. the dobscc vehicles, leaders first, are integrated over the step: the controller samples at
   its T_s, the vehicle FMU is stepped `--substeps` times per sample, and h, the gap and the
   time to collision are checked at every sub-step against the lead's motion;
4. each dobscc vehicle's exact position and speed go back to SUMO (moveTo, setPreviousSpeed),
   so SUMO's collision detection and the vehicles behind see the truth.

Outputs in --out: summary.json, summary.md, time_space.png, speeds.png.
"""

import argparse
import csv
import json
import math
import os
import shutil
import sys
import tempfile
import xml.etree.ElementTree as ET

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)

G = 9.81
STANDING = 0.1  # m/s: below it a car stands (for the stopped gap)
RANGE = 250.0  # sensor range: beyond it (or with no leader) a virtual lead holds this gap
MODELS = {"acc": ("DobsccAcc", "AccVehicle"), "acc_lag": ("DobsccAccLag", "AccVehicleLag")}
COMPARE = {"acc": "ACC", "cacc": "CACC", "krauss": "Krauss", "idm": "IDM"}


class ScenarioError(Exception):
    """A bad scenario or a SUMO that does not start: one line, exit 2."""


def sumo_binary():
    exe = shutil.which("sumo")
    if exe:
        return exe
    try:
        import sumo
        cand = os.path.join(sumo.SUMO_HOME, "bin", "sumo")
        if os.path.exists(cand):
            return cand
    except ImportError:
        pass
    raise ScenarioError("no sumo binary (the eclipse-sumo package of scripts/sumo-requirements.txt)")


def read_profiles(path):
    """vehicle -> [(t, speed)] from a CSV `vehicle,t,speed` (a scripted lead)."""
    out = {}
    with open(path) as f:
        for row in csv.DictReader(f):
            out.setdefault(row["vehicle"], []).append((float(row["t"]), float(row["speed"])))
    for v in out.values():
        v.sort()
    return out


def apply_profiles(traci, profiles, t):
    """Every scripted vehicle on the network drives at its profile's speed for time t."""
    ids = traci.vehicle.getIDList()
    for vid, points in profiles.items():
        if vid in ids:
            traci.vehicle.setSpeedMode(vid, 0)
            traci.vehicle.setSpeed(vid, profile_speed(points, t))


def profile_speed(points, t):
    """The scripted speed at t: linear between points (constant acceleration)."""
    if t <= points[0][0]:
        return points[0][1]
    for (t0, v0), (t1, v1) in zip(points, points[1:]):
        if t <= t1:
            return v0 + (v1 - v0) * (t - t0) / (t1 - t0)
    return points[-1][1]


def vtype_attributes(sumocfg, vtype):
    """The attributes of vType `vtype` in the scenario's route and additional files (for the
    SUMO-model comparison runs)."""
    try:
        cfg = ET.parse(sumocfg).getroot()
    except (ET.ParseError, OSError) as e:
        raise ScenarioError(f"{sumocfg}: not a SUMO configuration ({e})")
    base = os.path.dirname(os.path.abspath(sumocfg))
    files = []
    for tag in ("route-files", "additional-files"):
        for el in cfg.iter(tag):
            files += [os.path.join(base, f.strip()) for f in el.get("value", "").split(",") if f.strip()]
    for path in files:
        try:
            root = ET.parse(path).getroot()
        except (ET.ParseError, OSError):
            continue
        for el in root.iter("vType"):
            if el.get("id") == vtype:
                return dict(el.attrib)
    raise ScenarioError(f"{sumocfg}: no vType '{vtype}' in its route or additional files")


class Lead:
    """A leader's motion over one SUMO step, relative to t_k: distance travelled and speed."""

    def __init__(self, d0, v0, d1, v1, dt):
        self.v0, self.v1, self.dt = v0, v1, dt
        self.dx = d1 - d0
        self.kind = "ballistic"
        if abs(self.dx - v1 * dt) <= 1e-6 * max(1.0, self.dx) and abs(v1 - v0) > 1e-9:
            self.kind = "euler"  # the new speed over the whole step, a jump at t_k
        elif v1 == 0.0 and v0 > 0 and self.dx < v0 * dt / 2 - 1e-9:
            self.kind = "stop"  # constant deceleration to a stop inside the step
            self.t_stop = 2 * self.dx / v0
        self.accel = (v1 - v0) / dt if self.kind == "ballistic" else (
            -v0 / self.t_stop if self.kind == "stop" else -math.inf if v1 < v0 else math.inf)

    def at(self, s):
        """(distance since t_k, speed) at s seconds into the step."""
        if self.kind == "euler":
            return self.v1 * s, self.v1
        if self.kind == "stop":
            s = min(s, self.t_stop)
            return self.v0 * s - 0.5 * self.v0 / self.t_stop * s * s, self.v0 * (1 - s / self.t_stop)
        a = (self.v1 - self.v0) / self.dt
        return self.v0 * s + 0.5 * a * s * s, self.v0 + a * s


class Trajectory:
    """A dobscc vehicle's exact motion over the current step, as a lead for its follower."""

    def __init__(self, v_k):
        self.points = [(0.0, 0.0, v_k)]  # (s, distance since t_k, speed)

    def at(self, s):
        pts = self.points
        for (s0, d0, v0), (s1, d1, v1) in zip(pts, pts[1:]):
            if s <= s1 + 1e-12:
                w = 0.0 if s1 == s0 else (s - s0) / (s1 - s0)
                return d0 + w * (d1 - d0), v0 + w * (v1 - v0)
        return pts[-1][1], pts[-1][2]


class Driven:
    """One dobscc vehicle: its controller and vehicle FMUs and its record."""

    def __init__(self, vid, model, fmu_dir, sets, v0, v_d, t0, substeps):
        import cosim
        cname, pname = MODELS[model]
        self.id, self.model, self.substeps = vid, model, substeps
        self.ctrl = cosim.Fmu(os.path.join(fmu_dir, cname + ".fmu"), vid + ".controller")
        self.veh = cosim.Fmu(os.path.join(fmu_dir, pname + ".fmu"), vid + ".vehicle")
        self.ctrl.instantiate()
        self.veh.instantiate()
        csets = {"v_d": v_d}
        vsets = {"v0": v0, "z0": 1000.0, "v_l0": max(v0, 1.0)}
        for name, value in sets.items():
            scope, _, bare = name.partition(".")
            if bare and scope in ("ctrl", "veh"):
                (csets if scope == "ctrl" else vsets)[bare] = value
            else:
                if self.ctrl.has(name):
                    csets[name] = value
                if self.veh.has(name):
                    vsets[name] = value
        for fmu, values in ((self.ctrl, csets), (self.veh, vsets)):
            for name, value in values.items():
                if fmu.has(name):
                    fmu.set(name, value)
        for f in (self.ctrl, self.veh):
            f.enter_initialization(t0, None)
        for f in (self.ctrl, self.veh):
            f.exit_initialization()
        self.T = float(self.ctrl.get_reals(["T_s"])[0])
        p = self.ctrl.get_reals(["T_h", "d_standstill", "a_lead_max", "m", "c_d", "d_max",
                                 "d_bias_max"])
        self.T_h, self.d0, self.a_l, m, c_d, d_max, bias = p
        exo_bias = int(self.ctrl.get_ints(["exo_bias"])[0]) if self.ctrl.has("exo_bias") else 1
        dist = d_max + (bias if exo_bias else 0.0)
        m_min = float(self.ctrl.get_reals(["m_min"])[0]) if self.ctrl.has("m_min") else m
        # The powertrain model's headway fades below v_fade (T_h v^2 / v_fade there).
        self.v_fade = float(self.ctrl.get_reals(["v_fade"])[0]) if self.ctrl.has("v_fade") else 0.0
        self.b_e = c_d * G - G * dist / m_min
        self.t, self.p, self.v = t0, 0.0, v0
        self.inputs = [v.name for v in self.ctrl.md.modelVariables if v.causality == "input"]
        self.min_h = math.inf
        self.min_gap = math.inf
        self.min_ttc = math.inf
        self.stopped_gap = math.inf
        self.certified = True
        self.why = ""
        self.recoveries = []
        self.leader_changes = []
        # One segment per leader: its first sample, whether it was certified at its first
        # sample, when it was (again), and whether it lost a certificate it had.
        self.segments = []
        self.fallback_samples = 0
        self.peak_decel = 0.0
        self.lead_events = []
        self.leader = "<start>"
        # SUMO's odometer at the takeover, and where the vehicle was last put in SUMO
        # ((lane, position, our distance then), set by the loop)
        self.odo0 = 0.0
        self.placed = None

    def barrier(self, z, v, v_l):
        headway = v * v / self.v_fade if v < self.v_fade else v
        return (z - self.d0 - self.T_h * headway - v * v / (2 * self.b_e)
                + v_l * v_l / (2 * self.a_l))

    def step(self, t_k, dt, gap_k, lead, leader_id):
        """Integrates [t_k, t_k + dt] against `lead` (Lead, Trajectory, or None: the virtual
        lead at RANGE); returns this vehicle's Trajectory."""
        traj = Trajectory(self.v)
        p_k = self.p
        s = 0.0
        first = True
        while s < dt - 1e-12:
            h_s = min(self.T, dt - s)
            if lead is None:
                z, v_l = RANGE, self.v
            else:
                d_l, v_l = lead.at(s)
                z = gap_k + d_l - (self.p - p_k)
            new_leader = first and leader_id != self.leader
            meas = {"v": self.v, "z": z, "v_l": v_l,
                    # a new leader (cut-in, lane change, departure, the virtual lead): its
                    # checks restart there, not counted against the lead's class
                    "lead_changed": 1.0 if new_leader else 0.0}
            if "F" in self.inputs:
                meas["F"] = self.veh.get_reals(["F"])[0]
            self.ctrl.set_reals(self.inputs, [meas[n] for n in self.inputs])
            u, h = self.ctrl.get_reals(["u", "h"])
            ok, qp_status = self.ctrl.get_ints(["precondition_ok", "qp_status"])
            self.fallback_samples += qp_status
            if new_leader:
                # a new start, maybe outside the safe set
                event = {"t": round(t_k, 9), "leader": leader_id, "h": round(h, 4),
                         "gap": round(z, 3)}
                self.leader_changes.append(event)
                if h < 0:
                    self.recoveries.append(event)
                self.segments.append({"leader": leader_id, "t": round(t_k, 9),
                                      "h0": round(h, 4), "certified_at": None, "lost": None})
            seg = self.segments[-1]
            if ok and seg["certified_at"] is None:
                seg["certified_at"] = round(t_k + s, 9)
            if not ok and seg["certified_at"] is not None and seg["lost"] is None:
                # a certificate this leader's segment had is lost: the run is not certified
                seg["lost"] = round(t_k + s, 9)
                self.certified = False
                if self.lead_events and self.lead_events[-1]["t"] == round(t_k, 9):
                    e = self.lead_events[-1]
                    how = (f"its speed jumped by {e['speed_jump']} m/s (Euler update)"
                           if "speed_jump" in e else f"it braked at {-e['accel']} m/s2")
                    cause = f"lead {e['leader']} left the class: {how}"
                elif self.leader == "<start>":
                    cause = (f"its takeover at gap {z:.2f} m to {leader_id or 'no leader'}, "
                             f"h = {h:.2f} m: no certified input in its first step")
                else:
                    cause = f"h = {h:.3f} m: no certified input, or measurements outside the class"
                self.why = f"t = {t_k + s:.2f} s: {cause}"
            first = False
            self.veh.set("u", u)
            self.ctrl.do_step(self.t, h_s)
            for j in range(self.substeps):
                hh = h_s / self.substeps
                self.veh.do_step(self.t + j * hh, hh)
                s_j = s + (j + 1) * hh
                p, v = self.veh.get_reals(["p", "v"])
                self.peak_decel = max(self.peak_decel, (self.v - v) / hh)
                self.p, self.v = p, v
                traj.points.append((s_j, p - p_k, v))
                if lead is None:
                    continue
                d_l, v_l = lead.at(s_j)
                z = gap_k + d_l - (p - p_k)
                self.min_gap = min(self.min_gap, z)
                self.min_h = min(self.min_h, self.barrier(z, v, v_l))
                if v > v_l + 1e-9:
                    self.min_ttc = min(self.min_ttc, z / (v - v_l))
                if v < STANDING and v_l < STANDING:
                    self.stopped_gap = min(self.stopped_gap, z)
            self.t += h_s
            s += h_s
        self.leader = leader_id
        return traj

    def summary(self):
        fin = lambda x: None if not math.isfinite(x) else round(x, 4)  # noqa: E731
        # A segment that never certified (a leader that left before h was restored) lost
        # nothing; one that started certified, or was certified again, and stayed is certified.
        never = [sg for sg in self.segments if sg["certified_at"] is None]
        return {"id": self.id, "min_h": fin(self.min_h), "min_gap": fin(self.min_gap),
                "min_ttc": fin(self.min_ttc), "certified": self.certified, "why": self.why,
                "segments": len(self.segments), "fallback_samples": self.fallback_samples,
                "peak_decel": round(self.peak_decel, 3),
                "segments_certified": sum(sg["lost"] is None and sg["certified_at"] is not None
                                          for sg in self.segments),
                "segments_never_certified": never[:5],
                "stopped_gap": fin(self.stopped_gap), "recoveries": self.recoveries,
                "leader_changes": len(self.leader_changes),
                "lead_out_of_class": self.lead_events[:5],
                "lead_out_of_class_steps": len(self.lead_events)}

    def close(self):
        for f in (self.ctrl, self.veh):
            f.close()


def next_lanes(traci, lane, edge):
    """The junction's internal lanes (maybe none) and the lane of `edge` that `lane` leads to."""
    for link in traci.lane.getLinks(lane):
        to, via = link[0], link[4]
        if traci.lane.getEdgeID(to) == edge:
            inner = []
            while via:
                inner.append(via)
                nxt = [l[4] for l in traci.lane.getLinks(via) if l[4]]
                via = nxt[0] if nxt and nxt[0] != via and nxt[0].startswith(":") else ""
            return inner, to
    n = traci.edge.getLaneNumber(edge)
    return [], f"{edge}_0" if n else None


def place(traci, vid, lane, target):
    """Puts the vehicle `target` metres from the start of normal lane `lane` (negative: that
    far before it, on the junction leading to it), on along its route past the lane's end,
    junctions' internal lanes counted; returns (lane, position) for the next placement."""
    route, ridx = traci.vehicle.getRoute(vid), traci.vehicle.getRouteIndex(vid)
    edge = traci.lane.getEdgeID(lane)
    near = [j for j in (ridx, ridx - 1, ridx + 1) if 0 <= j < len(route) and route[j] == edge]
    idx = near[0] if near else ridx
    length = traci.lane.getLength(lane)
    while target > length and idx + 1 < len(route):
        inner, to = next_lanes(traci, lane, route[idx + 1])
        if to is None:
            break
        target -= length + sum(traci.lane.getLength(i) for i in inner)
        idx += 1
        lane, length = to, traci.lane.getLength(to)
    traci.vehicle.moveTo(vid, lane, min(max(target, 0.0), length))
    return lane, min(target, length)


def origin(traci, vid, driven, origins):
    """Where `vid` started on the road, measured from the start of the first departed
    vehicle's first edge (for the time-space diagram; 0 where the road does not connect)."""
    if vid not in origins:
        edge = traci.vehicle.getRoadID(vid)
        pos = traci.vehicle.getLanePosition(vid) - driven
        ref = origins.setdefault("", edge)
        at = 0.0
        if edge != ref and not edge.startswith(":"):
            try:
                at = traci.simulation.getDistanceRoad(ref, 0.0, edge, 0.0, True)
            except Exception:  # unreachable: libsumo raises its TraCIException
                at = 0.0
            if not (0.0 <= at < 1e7):
                at = 0.0
        origins[vid] = at + pos
    return origins[vid]


def end_time(traci, stop):
    """--stop, else the scenario's end time, else None (until the network is empty)."""
    if stop is not None:
        return stop
    end = traci.simulation.getEndTime()
    return end if end > 0 else None


UPDATE = []  # the --update option as SUMO arguments


def start_sumo(cfg, step, extra):
    """libsumo started on `cfg`; SUMO's own messages while it starts are kept off the terminal
    and put into the one line of a ScenarioError."""
    import libsumo
    args = [sumo_binary(), "-c", cfg, "--no-step-log", "true", "--no-warnings", "true",
            "--collision.action", "warn", "--collision.check-junctions", "true",
            "--duration-log.disable", "true"] + (["--step-length", str(step)] if step else []) + UPDATE + extra
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile("w+") as err:
        os.dup2(err.fileno(), 2)
        try:
            libsumo.start(args)
            failure = None
        except Exception as e:  # libsumo raises its own TraCIException / FatalTraCIError
            failure = e
        finally:
            os.dup2(saved, 2)
            os.close(saved)
        err.seek(0)
        said = " ".join(line.strip() for line in err if line.strip())
    if failure is not None:
        raise ScenarioError(f"SUMO did not start with {cfg}: {said or failure}")
    return libsumo


def accelerations(trace):
    """(t, a) from a trace of (t, distance, speed) at SUMO steps."""
    return [(t1, (v1 - v0) / (t1 - t0)) for (t0, _, v0), (t1, _, v1) in zip(trace, trace[1:])
            if t1 > t0]


def max_jerk(trace):
    acc = accelerations(trace)
    return max((abs(a1 - a0) / (t1 - t0) for (t0, a0), (t1, a1) in zip(acc, acc[1:]) if t1 > t0),
               default=0.0)


def string_stability(traces, order):
    """The largest amplification of speed oscillations from a vehicle to its follower along a
    platoon: the ratio of the L2 norms of their accelerations over the time both drive (<= 1:
    no amplification), None with fewer than two vehicles."""
    ratios = []
    for a, b in zip(order, order[1:]):
        aa = dict(accelerations(traces.get(a, [])))
        ab = dict(accelerations(traces.get(b, [])))
        both = [t for t in ab if t in aa]
        if len(both) < 10:
            continue
        na = math.sqrt(sum(aa[t] ** 2 for t in both))
        nb = math.sqrt(sum(ab[t] ** 2 for t in both))
        if na > 1e-9:
            ratios.append(nb / na)
    return round(max(ratios), 4) if ratios else None


def platoon_order(leaders):
    """Chains of vehicles following each other (leader -> follower), longest first."""
    followers = {}
    for f, l in leaders.items():
        if l is not None:
            followers.setdefault(l, f)
    heads = [v for v in leaders if leaders[v] is None or leaders[v] not in leaders] + \
        [l for l in followers if l not in leaders]
    chains = []
    for h in dict.fromkeys(heads):
        chain, seen = [h], {h}
        while chain[-1] in followers and followers[chain[-1]] not in seen:
            chain.append(followers[chain[-1]])
            seen.add(chain[-1])
        if len(chain) > 1:
            chains.append(chain)
    return sorted(chains, key=len, reverse=True)


def sumo_steps(traci, stop):
    """The start time of every SUMO step up to `stop` (or while vehicles are expected), with
    the vehicles that departed in it."""
    t_end = end_time(traci, stop)
    while traci.simulation.getMinExpectedNumber() > 0:
        t_k = traci.simulation.getTime()
        if t_end is not None and t_k >= t_end - 1e-9:
            return
        yield t_k, traci.simulation.getDepartedIDList()


def trace_sumo_vehicle(traci, traces, origins, vid, t):
    """A point (t, position along the plot's axis, speed) of a vehicle SUMO drives."""
    odo = traci.vehicle.getDistance(vid)
    traces.setdefault(vid, []).append(
        (round(t, 9), origin(traci, vid, odo, origins) + odo, traci.vehicle.getSpeed(vid)))


def run_dobscc(a, profiles):
    from fmpy import read_model_description  # noqa: F401  (fails early without fmpy)
    traci = start_sumo(a.sumocfg, a.step_length, [])
    dt = traci.simulation.getDeltaT()
    driven, traces, leaders_seen, finished, origins = {}, {}, {}, [], {}
    collisions = set()
    seen_vtype = False
    try:
        for t_k, departed in sumo_steps(traci, a.stop):
            for vid in departed:
                if traci.vehicle.getTypeID(vid) != a.vtype:
                    continue
                seen_vtype = True
                traci.vehicle.setSpeedMode(vid, 0)
                traci.vehicle.setLaneChangeMode(vid, 0)
                v0 = traci.vehicle.getSpeed(vid)
                v_d = min(traci.vehicle.getAllowedSpeed(vid), traci.vehicle.getMaxSpeed(vid))
                # the vType's abilities are the vehicle's force limits (tyre friction)
                limits = {"c_a": traci.vehicle.getAccel(vid) / G,
                          "c_d": traci.vehicle.getEmergencyDecel(vid) / G}
                driven[vid] = Driven(vid, a.model, a.fmu_dir, {**limits, **a.sets}, v0, v_d, t_k,
                                     a.substeps)
                driven[vid].odo0 = traci.vehicle.getDistance(vid)
            apply_profiles(traci, profiles, t_k + dt)
            for vid in list(driven):
                if vid not in traci.vehicle.getIDList():
                    # arrived (or removed by SUMO): its record is complete
                    d = driven.pop(vid)
                    finished.append(d.summary())
                    d.close()
                    print(f"sumo-loop: {vid} left the network at t = {t_k:.2f} s", file=sys.stderr)
            state = {}
            for vid, d in driven.items():
                lead = traci.vehicle.getLeader(vid, RANGE)
                if lead and lead[0]:
                    lid, gap = lead[0], lead[1] + traci.vehicle.getMinGap(vid)
                    state[vid] = (lid, gap, traci.vehicle.getDistance(lid), traci.vehicle.getSpeed(lid))
                else:
                    state[vid] = (None, RANGE, 0.0, 0.0)
                leaders_seen[vid] = state[vid][0]
            traci.simulation.step()
            for c in traci.simulation.getCollisions():
                if (c.collider, c.victim) not in collisions:
                    print(f"sumo-loop: t = {t_k + dt:.2f} s: SUMO collision {c.collider} -> {c.victim} ({c.type}, lane {c.lane}, pos {c.pos:.1f})", file=sys.stderr)
                collisions.add((c.collider, c.victim))
            ids = set(traci.vehicle.getIDList())
            trajs = {}
            pending = list(driven)
            while pending:
                progress = False
                for vid in list(pending):
                    lid, gap, d0, v0 = state[vid]
                    if lid in driven and lid not in trajs and lid in pending and \
                            not (lid in state and state[lid][0] == vid):
                        continue  # its dobscc leader first
                    d = driven[vid]
                    if lid is None:
                        lead = None
                    elif lid in trajs:
                        lead = trajs[lid]
                    elif lid in ids:
                        lead = Lead(d0, v0, traci.vehicle.getDistance(lid),
                                    traci.vehicle.getSpeed(lid), dt)
                        if lead.kind == "euler" or lead.accel < -d.a_l * (1 + 1e-9):
                            event = {"t": round(t_k, 9), "leader": lid, "update": lead.kind}
                            if lead.kind == "euler":
                                event["speed_jump"] = round(lead.v1 - lead.v0, 4)
                            else:
                                event["accel"] = round(lead.accel, 4)
                            d.lead_events.append(event)
                    else:
                        lead = None  # the leader left the network in this step
                    trajs[vid] = d.step(t_k, dt, gap, lead, lid)
                    pending.remove(vid)
                    progress = True
                if not progress:  # a ring of dobscc vehicles only: break it
                    vid = pending[0]
                    state[vid] = (None, RANGE, 0.0, 0.0)
            for vid, d in driven.items():
                if vid not in ids:
                    continue
                # SUMO moved the vehicle by its own rule; put it where it is: on from where
                # it was put last, by the distance it really drove.
                if d.placed is None:
                    # where it was inserted (a normal lane: vehicles depart on edges)
                    d.placed = (traci.vehicle.getLaneID(vid),
                                traci.vehicle.getLanePosition(vid) - (traci.vehicle.getDistance(vid) - d.odo0),
                                0.0)
                lane, pos, p_then = d.placed
                d.placed = place(traci, vid, lane, pos + d.p - p_then) + (d.p,)
                traci.vehicle.setPreviousSpeed(vid, d.v)
                traci.vehicle.setSpeed(vid, d.v)
                traces.setdefault(vid, []).append(
                    (round(t_k + dt, 9), origin(traci, vid, d.odo0 + d.p, origins) + d.p, d.v))
            for vid in ids:
                if vid not in driven:
                    trace_sumo_vehicle(traci, traces, origins, vid, t_k + dt)
        if not seen_vtype:
            raise ScenarioError(f"{a.sumocfg}: no vehicle of vType '{a.vtype}' departed")
    finally:
        summaries = finished + [d.summary() for d in driven.values()]
        done = {s["id"] for s in summaries}
        for d in driven.values():
            d.close()
        traci.close()
    return len(collisions), summaries, traces, leaders_seen, done, dt


def run_sumo_model(a, profiles, model):
    """The same scenario with the dobscc vehicles switched to SUMO's `model`."""
    attrs = vtype_attributes(a.sumocfg, a.vtype)
    attrs = {k: v for k, v in attrs.items() if k not in ("id", "carFollowModel")}
    tid = f"{a.vtype}__{model}"
    add = tempfile.NamedTemporaryFile("w", suffix=".add.xml", delete=False)
    body = " ".join(f'{k}="{v}"' for k, v in attrs.items())
    add.write(f'<additional><vType id="{tid}" carFollowModel="{COMPARE[model]}" {body}/></additional>\n')
    add.close()
    extra = ["--additional-files", add.name]
    cfg_adds = [el.get("value") for el in ET.parse(a.sumocfg).getroot().iter("additional-files")]
    if cfg_adds:
        base = os.path.dirname(os.path.abspath(a.sumocfg))
        extra = ["--additional-files", ",".join([os.path.join(base, f) for f in cfg_adds[0].split(",")]
                                                 + [add.name])]
    traci = start_sumo(a.sumocfg, a.step_length, extra)
    dt = traci.simulation.getDeltaT()
    rec, traces, leaders, collisions, origins = {}, {}, {}, set(), {}
    try:
        for t_k, departed in sumo_steps(traci, a.stop):
            for vid in departed:
                if traci.vehicle.getTypeID(vid) == a.vtype:
                    traci.vehicle.setType(vid, tid)
                    rec[vid] = {"id": vid, "min_gap": math.inf, "min_ttc": math.inf,
                                "max_jerk": 0.0, "stopped_gap": math.inf}
            apply_profiles(traci, profiles, t_k + dt)
            traci.simulation.step()
            collisions |= {(c.collider, c.victim) for c in traci.simulation.getCollisions()}
            ids = traci.vehicle.getIDList()
            for vid in ids:
                trace_sumo_vehicle(traci, traces, origins, vid, t_k + dt)
                if vid not in rec:
                    continue
                r = rec[vid]
                lead = traci.vehicle.getLeader(vid, RANGE)
                leaders[vid] = lead[0] if lead and lead[0] else None
                if lead and lead[0]:
                    gap = lead[1] + traci.vehicle.getMinGap(vid)
                    v, vl = traci.vehicle.getSpeed(vid), traci.vehicle.getSpeed(lead[0])
                    r["min_gap"] = min(r["min_gap"], gap)
                    if v > vl + 1e-9:
                        r["min_ttc"] = min(r["min_ttc"], gap / (v - vl))
                    if v < STANDING and vl < STANDING:
                        r["stopped_gap"] = min(r["stopped_gap"], gap)
    finally:
        traci.close()
        os.unlink(add.name)
    fin = lambda x: None if not math.isfinite(x) else round(x, 4)  # noqa: E731
    for vid, r in rec.items():
        r["max_jerk"] = max_jerk(traces.get(vid, []))
    vehicles = [{k: fin(v) if isinstance(v, float) else v for k, v in r.items()} for r in rec.values()]
    chains = platoon_order({v: leaders.get(v) for v in rec})
    return comparison_row(model, len(collisions), vehicles,
                          max((v["max_jerk"] for v in vehicles), default=None),
                          string_stability(traces, chains[0]) if chains else None)


def comparison_row(model, collisions, vehicles, jerk, stability):
    """One row of the comparison: a model's collisions and its vehicles' worst figures."""
    return {"model": model, "collisions": collisions, "vehicles": vehicles,
            "min_gap": min((v["min_gap"] for v in vehicles if v["min_gap"] is not None), default=None),
            "min_ttc": min((v["min_ttc"] for v in vehicles if v["min_ttc"] is not None), default=None),
            "max_jerk": jerk, "string_stability": stability}


def plots(traces, driven_ids, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8, 5))
    for vid, tr in sorted(traces.items()):
        t = [p[0] for p in tr]
        x = [p[1] for p in tr]
        ours = vid in driven_ids
        ax.plot(t, x, color="tab:blue" if ours else "0.5", lw=1.0 if ours else 0.8,
                label=None)
    ax.plot([], [], color="tab:blue", label="dobscc")
    ax.plot([], [], color="0.5", label="SUMO")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("position along the road (m)")
    ax.set_title("time-space diagram")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "time_space.png"), dpi=110)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(8, 4))
    for vid, tr in sorted(traces.items()):
        ours = vid in driven_ids
        ax.plot([p[0] for p in tr], [p[2] for p in tr], color="tab:blue" if ours else "0.5",
                lw=1.0 if ours else 0.8)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("speed (m/s)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "speeds.png"), dpi=110)
    plt.close(fig)


def markdown(summary):
    lines = [f"# {summary['scenario']}", "",
             f"SUMO step {summary['step_length']} s, model {summary['model']}, "
             f"SUMO collisions: {summary['collisions']}", "",
             "| vehicle | min h (m) | min gap (m) | min TTC (s) | stopped gap (m) | certified | recoveries |",
             "|---|---|---|---|---|---|---|"]
    for v in summary["vehicles"]:
        lines.append(f"| {v['id']} | {v['min_h']} | {v['min_gap']} | {v['min_ttc']} | "
                     f"{v['stopped_gap']} | {'yes' if v['certified'] else 'no: ' + v['why']} | "
                     f"{len(v['recoveries'])} |")
    if summary.get("compare"):
        lines += ["", "| car-following | collisions | min gap (m) | min TTC (s) | max jerk (m/s3) | string stability |",
                  "|---|---|---|---|---|---|"]
        for c in summary["compare"]:
            lines.append(f"| {c['model']} | {c['collisions']} | {c['min_gap']} | {c['min_ttc']} | "
                         f"{c['max_jerk']} | {c['string_stability']} |")
    return "\n".join(lines) + "\n"


def parse_sets(items):
    """NAME=VALUE pairs, read as scripts/cosim.py reads them."""
    import cosim
    try:
        return cosim.parse_set(items)
    except SystemExit as e:
        raise ScenarioError(str(e))


def main(argv=None):
    ap = argparse.ArgumentParser(description="SUMO scenario with its dobscc vehicles driven by the controller FMUs")
    ap.add_argument("--sumocfg", required=True)
    ap.add_argument("--vtype", default="dobscc")
    ap.add_argument("--model", default="acc", choices=sorted(MODELS))
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE")
    ap.add_argument("--out", required=True)
    ap.add_argument("--step-length", type=float, default=None,
                    help="SUMO step (s), default the scenario's")
    ap.add_argument("--stop", type=float, default=None, help="end time (s)")
    ap.add_argument("--update", choices=("ballistic", "euler"), default=None,
                    help="SUMO's position update rule (default the scenario's)")
    ap.add_argument("--substeps", type=int, default=5,
                    help="vehicle FMU steps per controller sample (h is checked at each)")
    ap.add_argument("--profile", help="CSV vehicle,t,speed: scripted speeds (default FILE.profile.csv beside the sumocfg)")
    ap.add_argument("--compare", default="", help="comma list of SUMO models: acc,cacc,krauss,idm")
    ap.add_argument("--fmu-dir", default=os.path.join(ROOT, "target", "fmu"))
    a = ap.parse_args(argv)
    try:
        if not os.path.isfile(a.sumocfg):
            raise ScenarioError(f"{a.sumocfg}: no such file")
        try:
            ET.parse(a.sumocfg)
        except ET.ParseError as e:
            raise ScenarioError(f"{a.sumocfg}: not well-formed XML ({e})")
        if a.step_length is not None and not (0 < a.step_length <= 10):
            raise ScenarioError(f"--step-length {a.step_length} must be in (0, 10] s")
        compare = [m.strip() for m in a.compare.split(",") if m.strip()]
        for m in compare:
            if m not in COMPARE:
                raise ScenarioError(f"--compare {m}: unknown (acc, cacc, krauss, idm)")
        a.sets = parse_sets(a.set)
        if a.update:
            UPDATE[:] = ["--step-method.ballistic", "true" if a.update == "ballistic" else "false"]
        vtype_attributes(a.sumocfg, a.vtype)  # the vType exists, before SUMO runs
        if a.profile is None:
            guess = os.path.splitext(a.sumocfg)[0] + ".profile.csv"
            a.profile = guess if os.path.exists(guess) else None
        profiles = read_profiles(a.profile) if a.profile else {}
        if not os.path.exists(os.path.join(a.fmu_dir, MODELS[a.model][0] + ".fmu")):
            raise ScenarioError(f"{a.fmu_dir}: no {MODELS[a.model][0]}.fmu (scripts/build-fmu)")
        collisions, vehicles, traces, leaders, done, dt = run_dobscc(a, profiles)
        os.makedirs(a.out, exist_ok=True)
        chains = platoon_order({v: leaders.get(v) for v in done})
        summary = {"scenario": os.path.basename(a.sumocfg), "step_length": dt, "model": a.model,
                   "update": a.update or "the scenario's",
                   "collisions": collisions, "vehicles": vehicles,
                   "string_stability": [{"platoon": c, "amplification": string_stability(traces, c)}
                                        for c in chains]}
        if compare:
            summary["compare"] = [comparison_row(
                "dobscc", collisions, vehicles,
                round(max((max_jerk(traces[v]) for v in done if v in traces), default=0.0), 4),
                summary["string_stability"][0]["amplification"]
                if summary["string_stability"] else None)]
            summary["compare"] += [run_sumo_model(a, profiles, m) for m in compare]
        plots(traces, done, a.out)
    except ScenarioError as e:
        print(f"sumo-loop: {e}", file=sys.stderr)
        return 2
    with open(os.path.join(a.out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    with open(os.path.join(a.out, "summary.md"), "w") as f:
        f.write(markdown(summary))
    print(markdown(summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())
