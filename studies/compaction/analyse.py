#!/usr/bin/env python3
"""Compaction studies: reads out/<case>.h5 (oedo run outputs), writes results.csv (one row per case
and pressure) and results.md (per case: the fitted exponents of P ~ phi^n with their windows and
standard errors, phi at the largest pressure, bonds broken, solver outcome, cost).

Fit windows (the paper gives none; Fig. 8 shows straight lines over about two decades of P):
  'low'  : P/P_o in [0.1, 10]   (the paper's elastic regime for E_d/E_o >= 360 lies here)
  'high' : P/P_o in [10, 1000]  (the plastic regime of 1 < E_d/E_o < 100)
Each fit is least squares of log P against log phi; the error is the standard error of the slope.
Cases with no file in out/ keep their committed rows of results.csv and their line of results.md
(out/ is not committed: the run files of earlier machines are gone, their tables are not).
Run: /usr/bin/python3 studies/compaction/analyse.py
"""
import csv
import glob
import os

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "out")
WINDOWS = {"low": (0.1, 10.0), "high": (10.0, 1000.0)}
COLUMNS = ["pressure", "phi", "height", "enthalpy", "energy_bonds", "bonds", "bonds_created", "bonds_broken",
           "dissipated", "contacts_per_particle", "rattlers", "max_overlap", "residual_relative", "residual_floor",
           "termination", "certified", "iterations", "passes", "cpu_seconds", "wall_seconds"]


def read_case(path):
    with h5py.File(path, "r") as f:
        steps = f["steps"]
        data = {c: np.array(steps[c]) if c in steps else np.full(int(steps.attrs["rows"]), np.nan)
                for c in COLUMNS}
        scene = f.attrs["scene"]
        if isinstance(scene, bytes):
            scene = scene.decode()
        x0 = np.array(f["snapshots/0/position"])
    data["N"] = len(x0)
    data["scene"] = scene
    return data


def committed_cases():
    """The cases of the committed results.csv, as read_case gives them (N from results.md), and
    each case's results.md line."""
    data, lines = {}, {}
    md = os.path.join(HERE, "results.md")
    if os.path.exists(md):
        with open(md) as f:
            for line in f:
                cells = [c.strip() for c in line.strip().strip("|").split("|")]
                if len(cells) > 2 and cells[1].isdigit():
                    lines[cells[0]] = line.rstrip("\n")
    csv_path = os.path.join(HERE, "results.csv")
    if not os.path.exists(csv_path):
        return data, lines
    with open(csv_path, newline="") as f:
        rows = {}
        for row in csv.DictReader(f):
            rows.setdefault(row["case"], []).append(row)
    for name, rs in rows.items():
        data[name] = {c: np.array([float(r[c]) for r in rs]) for c in COLUMNS}
        if name in lines:
            data[name]["N"] = int(lines[name].strip("|").split("|")[1])
    return data, lines


def run_files(prefix=""):
    """out/<case>.h5 of every case no run is writing. A run in progress keeps <case>.h5.partial beside
    its last checkpoint: that case keeps its committed rows until the run stops, so a rerun that is
    still short of the committed one does not replace it (E_d/E_o = 0.04 costs about 12 CPU hours)."""
    paths = sorted(glob.glob(os.path.join(OUT, prefix + "*.h5")))
    for path in paths:
        if os.path.exists(path + ".partial"):
            print(f"# {os.path.basename(path)[:-3]}: a run is writing it; its committed rows are kept")
    return [p for p in paths if not os.path.exists(p + ".partial")]


def all_cases(prefix=""):
    """Every case: read from out/<case>.h5 where the file is there, else from the committed tables."""
    data, _ = committed_cases()
    out = {k: v for k, v in data.items() if k.startswith(prefix)}
    for path in run_files(prefix):
        out[os.path.basename(path)[:-3]] = read_case(path)
    return dict(sorted(out.items()))


def fit_exponent(p, phi, lo, hi):
    sel = (p >= lo) & (p <= hi) & np.isfinite(phi)
    if sel.sum() < 4:
        return np.nan, np.nan, int(sel.sum())
    x, y = np.log(phi[sel]), np.log(p[sel])
    a = np.vstack([x, np.ones_like(x)]).T
    coef, res, _, _ = np.linalg.lstsq(a, y, rcond=None)
    n = len(x)
    resid = y - a @ coef
    s2 = resid @ resid / (n - 2)
    se = np.sqrt(s2 / ((x - x.mean()) ** 2).sum())
    return coef[0], se, n


def main():
    committed, committed_lines = committed_cases()
    fresh = {}
    for path in run_files():
        name = os.path.basename(path)[:-3]
        fresh[name] = read_case(path)
        fresh[name]["complete"] = os.path.exists(os.path.join(OUT, name + ".done"))
    cases = dict(sorted({**{k: v for k, v in committed.items() if k not in fresh}, **fresh}.items()))
    with open(os.path.join(HERE, "results.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["case"] + COLUMNS)
        for name, d in cases.items():
            for k in range(len(d["pressure"])):
                w.writerow([name] + [f"{d[c][k]:.10g}" for c in COLUMNS])
    lines = ["| case | N | complete | steps | phi(0.01) | phi(P_max) | n_low [0.1,10] | n_high [10,1000] | "
             "broken | worst resid / floor | not converged | cpu [s] |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, d in cases.items():
        p, phi = d["pressure"], d["phi"]
        if name not in fresh:
            if name in committed_lines:
                lines.append(committed_lines[name])
            continue
        if len(p) == 0:
            continue
        fits = {k: fit_exponent(p, phi, *w) for k, w in WINDOWS.items()}
        fmt = lambda t: "-" if not np.isfinite(t[0]) else f"{t[0]:.2f} ± {t[1]:.2f} ({t[2]})"
        floor = np.nan_to_num(d["residual_floor"])
        worst = np.max(d["residual_relative"] / np.maximum(1e-10, floor)) if len(p) else np.nan
        bad = int(np.sum(d["termination"] != 0))
        lines.append(f"| {name} | {d['N']} | {'yes' if d['complete'] else 'no'} | {len(p)} | "
                     f"{phi[0]:.4f} | {phi[-1]:.4f} at {p[-1]:.3g} | {fmt(fits['low'])} | {fmt(fits['high'])} | "
                     f"{int(np.nansum(d['bonds_broken']))} | {worst:.2g} | {bad} | {np.nansum(d['cpu_seconds']):.0f} |")
    text = "\n".join(lines) + "\n"
    with open(os.path.join(HERE, "results.md"), "w") as f:
        f.write(text)
    print(text)


if __name__ == "__main__":
    main()
