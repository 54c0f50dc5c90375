"""Helper of test_fmi_robustness: restores serialized states of a controller/plant pair in a
fresh process and prints the next 500 steps of the closed loop (u and the plant outputs per
line)."""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fmu_helpers import Model, default_step, loop_step, start  # noqa: E402

fmu_dir, state_dir, t, ctrl, plant = sys.argv[1], sys.argv[2], float(sys.argv[3]), sys.argv[4], sys.argv[5]
cm = Model(os.path.join(fmu_dir, ctrl + ".fmu"))
pm = Model(os.path.join(fmu_dir, plant + ".fmu"))
c, p = start(cm, name="c"), start(pm, name="p")
for i, s in enumerate((c, p)):
    with open(os.path.join(state_dir, f"state{i}.bin"), "rb") as f:
        s.setFMUstate(s.deSerializeFMUstate(f.read()))
T = default_step(cm)
for _ in range(500):
    print(" ".join(repr(x) for x in loop_step(cm, c, pm, p, t, T)))
    t += T
for s in (c, p):
    s.terminate()
    s.freeInstance()
