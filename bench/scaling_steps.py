#!/usr/bin/env python3
"""Scaling of whole compactions with N, from their output files (issue 5, item 4).

    bench/scaling_steps.py RUN.h5 [RUN.h5 ...]

Each file is one `oedo run` of the same protocol at another N. Prints, per N: steps, the first
pressure's CPU, the later steps' median and sum, Newton iterations, the CPU per iteration, and the
same split at P/P_o = 1 (loose and dense states), the worst relative residual and the peak memory
(read from RUN.h5.time, the output of `/usr/bin/time -v`, where there is one: bench/scaling.sh
writes it); then the least-squares exponent of each column against N, with its standard error.
Steps are matched by index, so every file must hold the same pressures (a stopped run counts only
the steps all files have).
"""
import os
import re
import math
import sys

import h5py
import numpy as np


def load(path):
    with h5py.File(path, "r", locking=False) as f:
        s = f["steps"]
        cols = {k: s[k][:] for k in ("pressure", "cpu_seconds", "iterations", "phi", "settled", "residual_relative")}
        n = int(f["snapshots"][sorted(f["snapshots"].keys())[0]]["position"].shape[0])
    cols["N"] = n
    cols["peak_kB"] = None
    if os.path.exists(path + ".time"):
        m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", open(path + ".time").read())
        cols["peak_kB"] = int(m.group(1)) if m else None
    return cols


def fit(ns, ys):
    """Slope of log y against log N and its standard error (nan below three points)."""
    x, y = np.log(ns), np.log(ys)
    b, a = np.polyfit(x, y, 1)
    if len(ns) < 3:
        return b, float("nan")
    res = y - (a + b * x)
    return b, math.sqrt(res @ res / (len(ns) - 2) / ((x - x.mean()) @ (x - x.mean())))


def main(paths):
    runs = sorted((load(p) for p in paths), key=lambda r: r["N"])
    steps = min(len(r["pressure"]) for r in runs)
    for r in runs[1:]:
        if not np.array_equal(r["pressure"][:steps], runs[0]["pressure"][:steps]):
            sys.exit("scaling_steps: the files do not hold the same pressures")
    rows = []
    for r in runs:
        cpu, its, p = r["cpu_seconds"][:steps], r["iterations"][:steps], r["pressure"][:steps]
        later = slice(1, steps)
        loose = (p < 1.0) & (np.arange(steps) > 0)
        dense = p >= 1.0
        rows.append({
            "N": r["N"], "steps": steps, "first": cpu[0], "later median": np.median(cpu[later]),
            "later sum": cpu[later].sum(), "total": cpu.sum(), "iterations": its[later].sum(),
            "ms / iteration": 1e3 * cpu[later].sum() / its[later].sum(),
            "loose sum": cpu[loose].sum(), "dense sum": cpu[dense].sum(),
            "phi_end": r["phi"][steps - 1], "unsettled": int((r["settled"][:steps] == 0).sum()),
            "worst": r["residual_relative"][:steps].max(), "peak_kB": r["peak_kB"],
        })
    keys = ["first", "later median", "later sum", "total", "iterations", "ms / iteration", "loose sum", "dense sum"]
    head = ["N", "steps"] + [k + (" [s]" if k not in ("iterations", "ms / iteration") else "") for k in keys] + \
           ["phi_end", "unsettled", "worst resid", "peak [MB]", "kB / particle"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for row in rows:
        peak = row["peak_kB"]
        cells = [str(row["N"]), str(row["steps"])] + [f"{row[k]:.4g}" for k in keys] + \
                [f"{row['phi_end']:.4f}", str(row["unsettled"]), f"{row['worst']:.2e}",
                 f"{peak / 1024:.0f}" if peak else "-", f"{peak / row['N']:.0f}" if peak else "-"]
        print("| " + " | ".join(cells) + " |")
    if len(rows) > 1:
        ns = np.array([row["N"] for row in rows], float)
        fits = []
        for k in keys:
            ys = np.array([row[k] for row in rows], float)
            if not (ys > 0).all():  # e.g. no dense steps below P/P_o = 1
                continue
            b, e = fit(ns, ys)
            fits.append(f"{k} N^{b:.2f}" + (f" ± {e:.2f}" if not math.isnan(e) else ""))
        print("\nexponents (least squares of log value against log N): " + "; ".join(fits))


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
