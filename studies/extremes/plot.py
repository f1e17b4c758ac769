#!/usr/bin/python3
"""Stability at the extremes: one figure, fig_outcomes.png, from results.csv (analyse.py).

A grid of cases (rows) x solvers (columns), each cell coloured by the run's outcome class and
labelled with the class, the converged steps out of all, and the worst relative residual.
"""
import csv
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.patches import Patch

HERE = os.path.dirname(os.path.abspath(__file__))
SOLVERS = ["newton", "lbfgs", "explicit", "explicit_tight"]
COLOURS = {  # green: converged; yellow/orange: fails, and says so; red/purple: never acceptable
    "ok": "#4daf4a", "floor": "#a6d96a", "near": "#d9ef8b",
    "passes": "#fee08b", "cap": "#fdae61", "stalled": "#f4a582", "failure": "#e08214",
    "stop rule": "#de77ae", "inconsistent": "#9970ab",
    "FALSE": "#d73027", "hang": "#b2182b", "crash": "#67001f", "NaN": "#000000",
}
LABEL = {"ok": "converged", "floor": "converged (round-off floor)", "near": "converged (< 10x tol)",
         "passes": "bond passes did not settle", "cap": "iteration cap", "stalled": "stalled",
         "failure": "failure", "stop rule": "stop rule fired, residual > 10 tol\n(a false convergence by definition)", "inconsistent": "inconsistent file",
         "FALSE": "false convergence", "hang": "hang (time limit)", "crash": "crash / internal error",
         "NaN": "NaN / Inf"}


def main():
    rows = [r for r in csv.DictReader(open(os.path.join(HERE, "results.csv"))) if not r["case"].startswith("bad:")]
    cases = list(dict.fromkeys(r["case"] for r in rows))
    by = {(r["case"], r["solver"]): r for r in rows}
    fig, ax = plt.subplots(figsize=(11, 0.62 * len(cases) + 2.4))
    used = set()
    for i, c in enumerate(cases):
        for j, s in enumerate(SOLVERS):
            r = by.get((c, s))
            if r is None:
                continue
            o = r["outcome"]
            used.add(o)
            ax.add_patch(plt.Rectangle((j, i), 1, 1, facecolor=COLOURS.get(o, "white"), edgecolor="white", lw=2))
            text = f"{o}  {r['steps_ok']}/{r['steps_total']}"
            if r["worst_residual"] not in ("", "nan"):
                text += f"\nres {float(r['worst_residual']):.1e}"
            colour = "white" if o in ("crash", "NaN", "hang", "FALSE") else "black"
            if r.get("explicit_cap_hits") not in (None, "", "0"):
                text += f"\nstep cap hit {r['explicit_cap_hits']}x"
            ax.text(j + 0.5, i + 0.5, text, ha="center", va="center", fontsize=7.5, color=colour)
    ax.set_xlim(0, len(SOLVERS))
    ax.set_ylim(len(cases), 0)
    ax.set_xticks([j + 0.5 for j in range(len(SOLVERS))])
    ax.set_xticklabels(SOLVERS)
    ax.xaxis.tick_top()
    ax.set_yticks([i + 0.5 for i in range(len(cases))])
    ax.set_yticklabels(cases)
    for side in ("top", "right", "bottom", "left"):
        ax.spines[side].set_visible(False)
    ax.tick_params(length=0)
    order = [k for k in COLOURS if k in used]
    ax.legend(handles=[Patch(facecolor=COLOURS[k], label=LABEL[k]) for k in order], loc="upper center",
              bbox_to_anchor=(0.5, -0.01), ncol=3, fontsize=8, frameon=False)
    ax.set_title("oedo at the extremes: outcome per case and solver (converged steps / steps; worst "
                 "residual relative to $\\pi a^2 P$)", fontsize=9, pad=24)
    fig.tight_layout()
    out = os.path.join(HERE, "fig_outcomes.png")
    fig.savefig(out, dpi=130)
    print("wrote", out)


if __name__ == "__main__":
    main()
