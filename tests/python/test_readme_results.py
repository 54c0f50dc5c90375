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
