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
        for f in (fig, fig.replace(".png", ".svg")):
            fresh, shipped = os.path.join(tmp_path, f), os.path.join(ROOT, "docs", "figures", f)
            assert os.path.exists(shipped), f
            assert filecmp.cmp(fresh, shipped, shallow=False), f"{f} differs from a fresh run"
            assert f"docs/figures/{f}" in readme, f"README does not show or link {f}"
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


def test_every_figure_has_labelled_axes_with_units_and_says_what_it_clips(tmp_path, fmu_dir):
    """Each axis has a label with a unit in parentheses; every line or patch with data is in a
    legend (or alone on its axes, named by the axis label); data outside an axis' limits is named
    in a note on that axis."""
    import numpy as np
    import plot
    results.run_all(str(tmp_path), fmu_dir=fmu_dir, progress=False)
    for name, fig in plot.build(str(tmp_path)):
        for ax in fig.axes:
            assert re.search(r"\(.+\)$", ax.get_ylabel()), (name, ax.get_ylabel())
            if ax.get_xlabel():
                assert re.search(r"\(.+\)$", ax.get_xlabel()), (name, ax.get_xlabel())
            lines = [ln for ln in ax.get_lines() if len(ln.get_xdata()) > 2]
            handles = set()
            for a in fig.axes:
                leg = a.get_legend()
                if leg:
                    handles |= {t.get_text() for t in leg.get_texts()}
            if len(lines) > 1:
                for ln in lines:
                    assert ln.get_label() in handles, (name, ln.get_label())
            lo, hi = ax.get_ylim()
            notes = " ".join(t.get_text() for t in ax.texts)
            for ln in lines:
                y = np.asarray(ln.get_ydata(), dtype=float)
                if y.size and (y.min() < lo - 1e-9 * abs(lo) or y.max() > hi + 1e-9 * abs(hi)):
                    assert "clipped" in notes, (name, ax.get_ylabel(), y.min(), y.max(), lo, hi)
        import matplotlib.pyplot as plt
        plt.close(fig)
