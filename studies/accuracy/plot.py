#!/usr/bin/env python3
"""Figures of the accuracy study from results.csv and out/per_step.npz (analyse.py):
fig_front.png     CPU against the worst residual, against max |phi - phi_ref|, against the RMS
                  displacement of the final structure: one marker series per solver
fig_phi.png       phi(P) of every setting and its difference from the reference
fig_residual.png  the relative residual left at every pressure, with the explicit rule's bound
"""
import csv
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
rows = list(csv.DictReader(open(os.path.join(HERE, "results.csv"))))
steps = np.load(os.path.join(HERE, "out", "per_step.npz"))
REF = "newton_1e-12"
STYLE = {"newton": ("o", "C0"), "lbfgs": ("s", "C1"), "explicit": ("^", "C2")}
FLOOR = 1e-6  # deviations below this are drawn on it (log axes)


def f(r, k):
    return float(r[k]) if r.get(k, "") != "" else np.nan


seed1 = [r for r in rows if r["group"] == "sweep" and r.get("cpu_median_s", "") != ""]
others = [r for r in rows if r["group"] == "sample" and r.get("dphi_max", "") != ""]
sample_dphi = max((f(r, "dphi_max") for r in others), default=np.nan)
pert = list(csv.DictReader(open(os.path.join(HERE, "perturbation.csv"))))
newton_pert = [p for p in pert if p["name"].startswith("newton")]
chaos_dphi = max((float(p["dphi_max"]) for p in newton_pert), default=np.nan)
chaos_rms = max((float(p["rms"]) for p in newton_pert), default=np.nan)

fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))
panels = [("res_worst", "worst relative residual over the 21 pressures", None, None, 0),
          ("dphi_max", "max over P of |phi - phi_ref|", sample_dphi, chaos_dphi, FLOOR),
          ("rms_displacement", "RMS displacement from the reference at P = 100 [2a]", None, chaos_rms, FLOOR)]
for ax, (key, label, band, chaos, floor) in zip(axes, panels):
    for solver, (m, c) in STYLE.items():
        sel = [r for r in seed1 if r["solver"] == solver and r["name"] != REF]
        x = [f(r, "cpu_median_s") for r in sel]
        y = [max(f(r, key), floor) for r in sel]
        ax.plot(x, y, m + "-", color=c, label=solver, ms=7)
        for i, (r, xi, yi) in enumerate(zip(sel, x, y)):
            if solver == "newton" and key != "res_worst" and i not in (0, len(sel) - 1):
                continue  # the newton points lie on each other: label the loosest and the tightest only
            capped = int(r["cap_hits"]) > 0
            ax.annotate(r["value"] + (" (cap)" if capped else ""), (xi, yi), textcoords="offset points",
                        xytext=(5, 4), fontsize=7, color=c)
    ref = next(r for r in seed1 if r["name"] == REF)
    ax.plot([f(ref, "cpu_median_s")], [max(f(ref, key), floor)], "k*", ms=12, label="newton 1e-12 (reference)")
    if band is not None and band == band:
        ax.axhline(band, color="gray", ls="--", lw=1)
        ax.text(0.12, band * 1.15, "seed-to-seed spread (newton 1e-12, seeds 2, 3)", fontsize=7, color="gray")
    if chaos is not None and chaos == chaos:
        ax.axhline(chaos, color="C3", ls=":", lw=1.2)
        ax.text(0.12, chaos * 0.6, "chaos floor: newton 1e-12 with every P x (1 + 1e-9 or 1e-6)", fontsize=7,
                color="C3")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("CPU seconds for the 21 pressures (median of repeats)")
    ax.set_ylabel(label)
    ax.grid(True, which="major", alpha=0.3)
axes[0].legend(fontsize=8, loc="center", bbox_to_anchor=(0.6, 0.55))
axes[1].set_title("values below %g drawn at %g" % (FLOOR, FLOOR), fontsize=8)
axes[2].set_title("values below %g drawn at %g" % (FLOOR, FLOOR), fontsize=8)
fig.suptitle("Accuracy against cost: N = 32, E_d/E_o = 1, pistons, P/P_o = 0.01 .. 100 "
             "(labels: tolerance, or explicit stop displacement [2a])", fontsize=10)
fig.tight_layout()
fig.savefig(os.path.join(HERE, "fig_front.png"), dpi=120)

names = [r["name"] for r in seed1]
fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 8), sharex=True)
P = steps[REF + "__pressure"]
ref_phi = steps[REF + "__phi"]
for r in seed1:
    n = r["name"]
    m, c = STYLE[r["solver"]]
    ls = {"1e-2": ":", "5e-3": ":", "1e-4": "--", "1e-3": "--"}.get(r["value"], "-")
    lw = 2.5 if n == REF else 1
    col = "k" if n == REF else c
    a1.plot(P, steps[n + "__phi"], ls, marker=m, ms=3, color=col, lw=lw, label=n)
    a2.plot(P, steps[n + "__phi"] - ref_phi, ls, marker=m, ms=3, color=col, lw=lw)
for r in others:
    n = r["name"]
    a1.plot(P, steps[n + "__phi"], "-", color="gray", lw=0.8, label=n + " (other sediment)")
    a2.plot(P, steps[n + "__phi"] - ref_phi, "-", color="gray", lw=0.8)
a1.set_xscale("log")
a1.set_ylabel("phi")
a1.legend(fontsize=7, ncol=2)
a2.set_ylabel("phi - phi_ref (newton 1e-12, seed 1)")
a2.set_xlabel("P / P_o")
a2.axhline(0, color="k", lw=0.5)
for a in (a1, a2):
    a.grid(True, alpha=0.3)
fig.tight_layout()
fig.savefig(os.path.join(HERE, "fig_phi.png"), dpi=120)

fig, axes = plt.subplots(1, 3, figsize=(15, 4.6), sharey=True)
# The explicit rule's bound: d / (alpha_max pi a^2 P), alpha_max = 1/360 for this scene (analyse.py)
for ax, solver in zip(axes, ["newton", "lbfgs", "explicit"]):
    sel = [r for r in seed1 if r["solver"] == solver]
    for i, r in enumerate(sel):
        n = r["name"]
        line, = ax.plot(P, steps[n + "__residual"], "-", marker=STYLE[solver][0], ms=3, color="C%d" % i,
                        label=n)
        if solver == "explicit":
            bound = float(r["value"]) * 360 / (0.5 * P)
            ax.plot(P, bound, ":", color=line.get_color(), lw=1)
            cap = steps[n + "__termination"] == 1
            ax.plot(P[cap], steps[n + "__residual"][cap], "x", color="k", ms=8)
        elif r["value"]:
            ax.axhline(float(r["value"]), color=line.get_color(), ls=":", lw=0.8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("P / P_o")
    ax.set_title(solver + (": dotted = the rule's bound 720 d / P, x = step cap" if solver == "explicit"
                           else ": dotted = tolerance"), fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(True, alpha=0.3)
axes[0].set_ylabel("relative residual left (residual_relative)")
fig.tight_layout()
fig.savefig(os.path.join(HERE, "fig_residual.png"), dpi=120)
print("wrote fig_front.png fig_phi.png fig_residual.png")
