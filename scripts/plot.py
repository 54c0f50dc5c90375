#!/usr/bin/env python3
"""Figures from the demo's co-simulation CSVs (scripts/results.py): the paper's Figs. 2-4 for
its Section V as published (SCC, DOBSCC with (13), sampled-data DOBSCC), and Fig. 5, an
emergency stop of the lead with the product defaults.

    python3 scripts/plot.py --runs out --out out
"""

import argparse
import csv
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

# No timestamps or version strings in the files: a fresh run gives the same bytes.
SAVE = {"dpi": 110, "metadata": {"Software": None}}
SAVE_SVG = {"metadata": {"Date": None, "Creator": None}}
STYLE = {
    "SCC": dict(color="tab:red", ls="--"),
    "DOBSCC (13)": dict(color="tab:orange", ls="-."),
    "sampled-data DOBSCC (21)": dict(color="tab:blue"),
}


def load(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def save(fig, out, name):
    """The figure as PNG and, beside it, SVG (vector, for print)."""
    fig.savefig(os.path.join(out, name + ".png"), **SAVE)
    fig.savefig(os.path.join(out, name + ".svg"), **SAVE_SVG)
    plt.close(fig)


def build(runs_dir):
    """The four figures as (file name, Figure), not yet saved (tests inspect their axes)."""
    plt.rcParams.update({"font.size": 9, "svg.hashsalt": "dobscc", "svg.fonttype": "none"})
    runs = {
        "SCC": load(os.path.join(runs_dir, "paper-scc.csv")),
        "DOBSCC (13)": load(os.path.join(runs_dir, "paper-dobscc.csv")),
        "sampled-data DOBSCC (21)": load(os.path.join(runs_dir, "paper-dobscc-sampled.csv")),
    }
    built = []

    # Fig. 2: speeds (with the lead), gap, force, slack.
    fig, axes = plt.subplots(4, 1, figsize=(8, 9.5), sharex=True)
    first = next(iter(runs.values()))
    axes[0].plot(first["t"], first["v_l"], color="k", lw=0.8, label="lead v_l")
    for name, r in runs.items():
        axes[0].plot(r["t"], r["v"], label=name, **STYLE[name])
        axes[1].plot(r["t"], r["z"], label=name, **STYLE[name])
        axes[2].plot(r["t"], r["u"], label=name, **STYLE[name])
        axes[3].plot(r["t"], r["delta"], label=name, **STYLE[name])
    axes[0].set_ylabel("speed (m/s)")
    axes[1].set_ylabel("gap z (m)")
    axes[2].set_ylabel("wheel force u (N)")
    # The first samples brake or accelerate at the input bounds; the scale shows the rest, and
    # says what it leaves out.
    settled = np.concatenate([r["u"][r["t"] > 0.5] for r in runs.values()])
    pad = 0.1 * (settled.max() - settled.min())
    axes[2].set_ylim(settled.min() - pad, settled.max() + pad)
    early = np.concatenate([r["u"][r["t"] <= 0.5] for r in runs.values()])
    lo, hi = axes[2].get_ylim()
    beyond = [f"{v:+.0f} N" for v in (early.min(), early.max()) if v < lo or v > hi]
    if beyond:
        axes[2].text(0.99, 0.04, "axis clipped before t = 0.5 s: u reaches " + " and ".join(beyond),
                     transform=axes[2].transAxes, ha="right", va="bottom", fontsize=8,
                     color="0.3")
    axes[3].set_ylabel(r"CLF slack $\delta$ (m$^2$/s$^3$)")
    # delta >= 0: a symmetric-log axis from 0 (linear below 1, logarithmic above).
    axes[3].set_yscale("symlog", linthresh=1.0)
    axes[3].set_ylim(bottom=0.0)
    axes[0].legend(loc="upper right")
    axes[-1].set_xlabel("t (s)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    fig.suptitle("Fig. 2 (paper scenario): speed, gap, wheel force and CLF slack")
    fig.tight_layout()
    built.append(("fig2_v_z_u_delta", fig))

    # Fig. 3: h between samples, with a zoom on the approach to h = 0, and V.
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    for name, r in runs.items():
        axes[0].plot(r["t"], r["h_min"], label=name, **STYLE[name])
        axes[1].plot(r["t"], r["h_min"], label=name, **STYLE[name])
        axes[2].plot(r["t"], np.maximum(r["V"], 1e-6), label=name, **STYLE[name])
    for ax in axes[:2]:
        ax.axhline(0.0, color="k", lw=0.8)
    axes[0].set_ylabel("min h over each step (m)")
    axes[1].set_ylabel("min h, zoom to |h| < 0.5 (m)")
    axes[1].set_ylim(-0.5, 0.5)
    unsafe = axes[1].fill_between([0, 20], -0.5, 0, color="tab:red", alpha=0.08, hatch="//",
                                  edgecolor="tab:red", lw=0, label="unsafe (h < 0)")
    axes[1].legend(handles=[unsafe], loc="lower right")
    axes[1].text(0.01, 0.96, "zoom: the axis is clipped to |h| < 0.5 m (whole range above)",
                 transform=axes[1].transAxes, ha="left", va="top", fontsize=8, color="0.3")
    axes[2].set_ylabel(r"CLF V (m$^2$/s$^2$)")
    axes[2].set_yscale("log")
    axes[2].set_xlabel("t (s)")
    axes[0].legend(loc="upper right")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    fig.suptitle("Fig. 3 (paper scenario): barrier h, minimum between samples, and CLF V")
    fig.tight_layout()
    built.append(("fig3_h_V", fig))

    # Fig. 4: estimation error and its certified bound, log scale, the whole run.
    dob = runs["sampled-data DOBSCC (21)"]
    fig, ax = plt.subplots(figsize=(8, 3.8))
    ax.semilogy(dob["t"], np.maximum(np.abs(dob["dtheta"] - dob["d_hat"]), 1e-12),
                label=r"$|\theta_d - \hat d|$, the estimation error", color="tab:blue", lw=0.8)
    ax.semilogy(dob["t"], dob["e_bound"], color="k", ls=":", label=r"certified bound $\bar e$")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("estimation error (kg)")
    ax.grid(True, alpha=0.3, which="both")
    ax.legend(loc="upper right")
    fig.suptitle("Fig. 4 (paper scenario): error of the sampled observer and its envelope")
    fig.tight_layout()
    built.append(("fig4_estimation_error", fig))

    # Fig. 5: the lead stops at 9 m/s^2 from 30 m/s, product defaults.
    em = load(os.path.join(runs_dir, "emergency.csv"))
    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    axes[0].plot(em["t"], em["v_l"], color="k", lw=0.8, label="lead v_l")
    axes[0].plot(em["t"], em["v"], color="tab:blue", label="follower v")
    axes[0].set_ylabel("speed (m/s)")
    axes[0].legend(loc="upper right")
    axes[1].plot(em["t"], em["z"], color="tab:blue", label="gap z")
    axes[1].axhline(2.0, color="tab:red", ls="--", lw=0.8, label="d_standstill = 2 m")
    axes[1].set_ylabel("gap z (m)")
    axes[1].legend(loc="upper right")
    axes[2].plot(em["t"], em["h_min"], color="tab:blue")
    axes[2].axhline(0.0, color="k", lw=0.8)
    # From min(0, h): no axis height spent on negative values that never occur.
    axes[2].set_yscale("symlog", linthresh=0.1)
    axes[2].set_ylim(bottom=min(0.0, float(em["h_min"].min())))
    axes[2].set_ylabel("min h over each step (m)")
    axes[2].set_xlabel("t (s)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    fig.suptitle("Fig. 5: emergency stop of the lead (braking-distance barrier, defaults)")
    fig.tight_layout()
    built.append(("fig5_emergency_stop", fig))
    return built


def figures(runs_dir, out):
    """Writes the four figures (PNG and SVG) into `out`; returns the PNG paths."""
    os.makedirs(out, exist_ok=True)
    paths = []
    for name, fig in build(runs_dir):
        save(fig, out, name)
        paths.append(os.path.join(out, name + ".png"))
    return paths


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", default="out", help="folder with the results.py CSVs")
    ap.add_argument("--out", default="out")
    a = ap.parse_args(argv)
    for p in figures(a.runs, a.out):
        print(f"wrote {p}")


if __name__ == "__main__":
    main()
