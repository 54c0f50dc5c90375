"""Helper of test_fmi_robustness: restores serialized states in a fresh process and prints the
next 500 steps of the closed loop (u v z h_min per line)."""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fmu_helpers import Model, start  # noqa: E402

fmu_dir, state_dir, t = sys.argv[1], sys.argv[2], float(sys.argv[3])
cm = Model(os.path.join(fmu_dir, "DobsccAcc.fmu"))
pm = Model(os.path.join(fmu_dir, "AccVehicle.fmu"))
c, p = start(cm, name="c"), start(pm, name="p")
for i, s in enumerate((c, p)):
    with open(os.path.join(state_dir, f"state{i}.bin"), "rb") as f:
        s.setFMUstate(s.deSerializeFMUstate(f.read()))
for _ in range(500):
    v, z, v_l, h_min = p.getReal(pm.vr("v", "z", "v_l", "h_min"))
    c.setReal(cm.vr("v", "z", "v_l"), [v, z, v_l])
    u = c.getReal(cm.vr("u"))[0]
    p.setReal(pm.vr("u"), [u])
    c.doStep(t, 0.01)
    p.doStep(t, 0.01)
    print(repr(u), repr(v), repr(z), repr(h_min))
    t += 0.01
for s in (c, p):
    s.terminate()
    s.freeInstance()
