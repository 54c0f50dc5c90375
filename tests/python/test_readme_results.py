"""The README's results table and its figures are what a fresh run produces (scripts/results.py,
which ./scripts/demo runs); `.venv/bin/python scripts/results.py --update` refreshes them."""

import filecmp
import os
import re

import results
from conftest import ROOT


def test_readme_table_and_figures_equal_a_fresh_run(fmu_dir, tmp_path):
    summaries, table = results.run_all(str(tmp_path), fmu_dir=fmu_dir, progress=False)
    with open(os.path.join(ROOT, "README.md")) as f:
        readme = f.read()
    block = re.search(r"<!-- BEGIN RESULTS -->\n(.*?)<!-- END RESULTS -->", readme, re.S)
    assert block, "README.md lacks the RESULTS markers"
    assert block.group(1) == table, "README results differ from a fresh run: run scripts/results.py --update"
    for fig in results.FIGURES:
        fresh, shipped = os.path.join(tmp_path, fig), os.path.join(ROOT, "docs", "figures", fig)
        assert os.path.exists(shipped), fig
        assert filecmp.cmp(fresh, shipped, shallow=False), f"{fig} differs from a fresh run"
        assert f"docs/figures/{fig}" in readme, f"README does not show {fig}"
    # What the README says about these runs holds in them.
    assert summaries["paper-scc"]["min_h"] < 0 and summaries["paper-dobscc"]["min_h"] < 0
    for name in ("paper-dobscc-sampled", "default", "emergency"):
        s = summaries[name]
        assert s["min_h"] >= 0 and s["certified"] and s["qp_infeasible_steps"] == 0, (name, s)
    assert summaries["emergency"]["final_z"] >= 2.0


def test_every_readme_row_names_the_command_that_reproduces_it(fmu_dir):
    import json
    import shlex
    import subprocess
    import sys
    with open(os.path.join(ROOT, "README.md")) as f:
        block = re.search(r"<!-- BEGIN RESULTS -->\n(.*?)<!-- END RESULTS -->", f.read(), re.S)
    rows = [r for r in block.group(1).splitlines()[2:] if r.strip()]
    assert len(rows) == len(results.RUNS)
    for row in rows:
        cells = [c.strip() for c in row.strip().strip("|").split("|")]
        cmd = shlex.split(cells[-1].strip("`"))
        assert cmd[:2] == [".venv/bin/python", "scripts/cosim.py"], cells[-1]
        out = subprocess.run([sys.executable, os.path.join(ROOT, cmd[1]), *cmd[2:],
                              "--fmu-dir", fmu_dir], capture_output=True, text=True, check=True,
                             cwd=ROOT)
        summary = json.loads(out.stdout.strip().splitlines()[-1])
        assert results.row_cells(summary) == cells[2:-1], (cells[-1], summary)
