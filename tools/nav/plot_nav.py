#!/usr/bin/python3
"""Charts for `cathlab bench-nav`: the stability map and tip error vs time per step."""
import csv
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

out = sys.argv[1] if len(sys.argv) > 1 else "."

p = os.path.join(out, "nav_stability.csv")
if os.path.exists(p):
    rows = list(csv.DictReader(open(p)))
    methods = sorted({r["method"] for r in rows})
    elems = sorted({float(r["element_mm"]) for r in rows})
    colour = {"converge": "tab:green", "escape": "tab:orange", "diverge": "tab:red"}
    fig, axes = plt.subplots(len(methods), len(elems), figsize=(3.2 * len(elems), 3.0 * len(methods)), squeeze=False)
    for i, m in enumerate(methods):
        for j, e in enumerate(elems):
            ax = axes[i][j]
            for r in rows:
                if r["method"] == m and float(r["element_mm"]) == e:
                    ax.scatter(float(r["step_mm"]), float(r["alpha"]), c=colour[r["outcome"]], s=80, marker="s")
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_title(f"{m}\nelement {e:g} mm", fontsize=8)
            ax.set_xlabel("insertion step [mm]", fontsize=8)
            ax.set_ylabel("alpha [N/m^2]", fontsize=8)
    handles = [plt.Line2D([], [], marker="s", ls="", c=c, label=k) for k, c in colour.items()]
    fig.legend(handles=handles, loc="upper right")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "nav_stability.png"), dpi=110)
    print("wrote", os.path.join(out, "nav_stability.png"))

p = os.path.join(out, "nav_accuracy.csv")
if os.path.exists(p):
    rows = list(csv.DictReader(open(p)))
    fig, ax = plt.subplots(figsize=(7, 5))
    for sweep in sorted({r["sweep"] for r in rows}):
        pts = sorted((float(r["ms_per_step"]), max(float(r["tip_error_mm"]), 1e-4), r["value"]) for r in rows if r["sweep"] == sweep)
        ax.plot([q[0] for q in pts], [q[1] for q in pts], "o-", label=sweep)
        for q in pts:
            ax.annotate(q[2], (q[0], q[1]), fontsize=6)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.axhline(0.5, ls="--", c="grey")
    ax.set_xlabel("time per 2 mm step [ms]")
    ax.set_ylabel("tip error vs reference [mm]")
    ax.set_title("Cobra C2 from the femoral access, builtin aortic_arch_I")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "nav_accuracy.png"), dpi=110)
    print("wrote", os.path.join(out, "nav_accuracy.png"))
