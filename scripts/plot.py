#!/usr/bin/env python3
"""The paper's Figs. 2-4 from co-simulation CSVs (scripts/cosim.py), SCC against DOBSCC:
fig2 v, z, u, delta; fig3 h and V; fig4 the estimation error dtheta - d_hat.

    python3 scripts/plot.py out/scc.csv out/dobscc-sampled.csv --out out
"""

import argparse
import csv
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def load(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scc")
    ap.add_argument("dobscc")
    ap.add_argument("--out", default="out")
    ap.add_argument("--label", default="sampled-data DOBSCC")
    a = ap.parse_args(argv)
    scc, dob = load(a.scc), load(a.dobscc)
    os.makedirs(a.out, exist_ok=True)
    style = {"SCC": dict(color="tab:red", ls="--"), a.label: dict(color="tab:blue")}
    runs = {"SCC": scc, a.label: dob}

    fig, axes = plt.subplots(4, 1, figsize=(8, 10), sharex=True)
    for ax, key, ylabel in zip(axes, ["v", "z", "u", "delta"], ["v (m/s)", "z (m)", "u (N)", "delta"]):
        for name, r in runs.items():
            ax.plot(r["t"], r[key], label=name, **style[name])
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
    axes[0].legend()
    axes[-1].set_xlabel("t (s)")
    fig.suptitle("Fig. 2: speed, gap, wheel force and CLF slack")
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "fig2_v_z_u_delta.png"), dpi=110)

    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for name, r in runs.items():
        axes[0].plot(r["t"], r["h_min"], label=f"{name}: min h over each step", **style[name])
        axes[1].plot(r["t"], r["V"], label=name, **style[name])
    axes[0].axhline(0.0, color="k", lw=0.8)
    axes[0].set_ylabel("h (m)")
    axes[0].set_ylim(min(-1.0, 1.2 * scc["h_min"].min()), 10.0)
    axes[1].set_ylabel("V (m2/s2)")
    axes[1].set_yscale("log")
    axes[1].set_xlabel("t (s)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend()
    fig.suptitle("Fig. 3: barrier h (minimum between samples) and CLF V")
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "fig3_h_V.png"), dpi=110)

    fig, ax = plt.subplots(figsize=(8, 3.5))
    e = dob["dtheta"] - dob["d_hat"]
    ax.plot(dob["t"], e, label="dtheta - d_hat", color="tab:blue")
    ax.plot(dob["t"], dob["e_bound"], color="tab:gray", ls=":", label="certified bound")
    ax.plot(dob["t"], -dob["e_bound"], color="tab:gray", ls=":")
    ax.set_xlim(0, 2)
    ax.set_ylim(-1.1 * np.abs(e).max(), 1.1 * np.abs(e).max())
    ax.set_xlabel("t (s)")
    ax.set_ylabel("estimation error (kg)")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.suptitle("Fig. 4: disturbance estimation error of the sampled observer")
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "fig4_estimation_error.png"), dpi=110)
    print(f"wrote {a.out}/fig2_v_z_u_delta.png, fig3_h_V.png, fig4_estimation_error.png")


if __name__ == "__main__":
    main()
