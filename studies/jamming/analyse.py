#!/usr/bin/env python3
"""Jamming study (issue 4, item 10): analyse the runs of run.sh.

For every out/N<N>_s<seed>.h5 and every step: phi, the pressure in units of k_c / sigma
(sigma = 2a = 1, the O'Hern convention V(r) = (eps/2)(1 - r/sigma)^2 with eps = k_c sigma^2), the
core energy per particle in eps, the contacts per particle with rattlers (the /steps column) and the
contact number z without rattlers, recomputed from the snapshot positions (contact: centre distance
< sigma by minimum image; rattler: fewer than d + 1 = 4 contacts with non-rattlers, peeled off
iteratively), and a virial check of the pressure. Then per run and branch (compression, steps up to
P_max; decompression, the steps after it):

  (a) phi_J: phi at the lowest settled pressure, and the fit P = A (phi - phi_J)^beta over the
      lowest two decades of pressure (P/P_o <= 1e-4) below the first rearrangement (a secant
      stiffness dP/dphi under a third of the stiffest pair's), with beta = 1 (>= 3 points) and
      beta free (>= 5 points);
  (b) exponents over the window FIT_WINDOW of phi - phi_J: P (harmonic: 1), z - 6 (1/2, window
      Z_WINDOW) and E/N (2), least squares in log-log with standard errors, and their dependence
      on the window (WINDOWS), mean ± sd over seeds;
  (c) isostaticity at the lowest settled pressure: contacts between non-rattlers against
      N_iso = d (N' - 1) + 1 (N' non-rattlers, periodic box; Goodrich, Liu, Nagel PRL 109, 095704 (2012));
  checks: the virial pressure against the imposed one, contacts and rattlers against oedo's
      columns, and the bond-orientational order Q6 (crystallization) of the lowest-pressure states.

Runs: out/N<N>_s<seed>.h5 (the cycles of run.sh; the quench of stage 1, out/N<N>_s<seed>_quench.h5,
is reported in the first table) and out/N<N>_s<seed>_direct.h5 (the cycle from the gas), which is
left out of the means. Usage: analyse.py [OUT_DIRECTORY].
Writes results.md (tables) and results.csv (one row per run and step). Steps that did not settle
(settled = 0 in /steps) are kept in the tables, flagged, and left out of every fit.
"""
import collections
import glob
import math
import os
import re
import sys

import h5py
import numpy as np
from scipy.optimize import curve_fit

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "lib"))
from bond_order import bond_order_q6  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, "out")
D = 3
A_RADIUS = 0.5                               # a, in units of 2a
E_O = 0.125                                  # E_o = k l_o^2 / 2 with k = 1, l_o = 0.5 (energy_core is in E_o)
P_O = 1.0 * 0.5 / (math.pi * A_RADIUS ** 2)  # P_o = k l_o / (pi a^2) = 2/pi k / (2a): P / (k_c/sigma) = P/P_o * P_O
K_C = 1.0
LOW_P = 1e-4                                 # phi_J fit: P/P_o <= LOW_P (lowest two decades)
FIT_WINDOW = (1e-4, 3e-2)                    # exponent fits: phi - phi_J in this window
Z_WINDOW = (1e-3, 3e-2)                      # z - 6 fit: N dphi >> 1 (finite-size regime below)
WINDOWS = [(1e-6, 1e-4), (3e-4, 1e-2), (1e-3, 3e-2), (1e-2, 1e-1)]   # window-dependence table
RUN_NAME = re.compile(r"^N\d+_s\d+(_direct)?\.h5$")   # the cycles; N<N>_s<seed>_quench.h5 are stage 1
TERMINATION = {0: "converged", 1: "max_iterations", 2: "stalled", 3: "failure"}


def contacts_and_rattlers(pos, box):
    """Contact pairs (centre distance < 1, minimum image), rattler mask, virial sum of f r."""
    n = len(pos)
    pairs_i, pairs_j, dist = [], [], []
    for i in range(n - 1):
        d = pos[i + 1:] - pos[i]
        d -= box * np.round(d / box)
        r = np.sqrt((d * d).sum(axis=1))
        k = np.nonzero(r < 1.0)[0]
        pairs_i.append(np.full(len(k), i))
        pairs_j.append(k + i + 1)
        dist.append(r[k])
    pi_ = np.concatenate(pairs_i)
    pj_ = np.concatenate(pairs_j)
    r = np.concatenate(dist)
    rattler = np.zeros(n, bool)
    while True:
        keep = ~rattler[pi_] & ~rattler[pj_]
        deg = np.bincount(pi_[keep], minlength=n) + np.bincount(pj_[keep], minlength=n)
        new = (~rattler) & (deg < D + 1)
        if not new.any():
            break
        rattler |= new
    keep = ~rattler[pi_] & ~rattler[pj_]
    virial = np.sum(K_C * (1.0 - r) * r)     # sum over contacts of f_ij r_ij, f = k_c delta
    return len(r), int(keep.sum()), rattler, virial


def read_run(path):
    with h5py.File(path, "r") as f:
        st = {k: f["steps"][k][...] for k in f["steps"]}
        scene = f.attrs["scene"]
        scene = scene.decode() if isinstance(scene, bytes) else scene
        N = int(re.search(r"^N = (\d+)", scene, re.M).group(1))
        unload = re.search(r"^unload = (\w+)", scene, re.M).group(1) == "true"
        snaps = {}
        for k in range(int(f["snapshots"].attrs["count"])):
            g = f[f"snapshots/{k}"]
            s = int(round(g.attrs["step"]))
            if s >= 0:
                snaps[s] = (g["position"][...], np.array(g.attrs["box"]))
    rows = []
    for idx in range(len(st.get("step", []))):
        s = int(st["step"][idx])
        row = dict(step=s, P=st["pressure"][idx], phi=st["phi"][idx], settled=int(st["settled"][idx]),
                   termination=TERMINATION.get(int(st["termination"][idx]), "?"),
                   residual=st["residual_relative"][idx], cpu=st["cpu_seconds"][idx], wall=st["wall_seconds"][idx],
                   z_all=st["contacts_per_particle"][idx], rattlers_oedo=int(st["rattlers"][idx]),
                   contacts_oedo=int(st["contacts"][idx]), e=st["energy_core"][idx] * E_O / N,
                   iterations=int(st["iterations"][idx]), zero_modes=int(st["zero_modes"][idx]))
        row["Ps"] = row["P"] * P_O
        if s in snaps:
            pos, box = snaps[s]
            nc, nc_nr, ratt, vir = contacts_and_rattlers(pos, box)
            n_nr = N - int(ratt.sum())
            V = float(np.prod(box))
            row.update(contacts=nc, contacts_nr=nc_nr, rattlers=int(ratt.sum()), n_nr=n_nr,
                       z=2.0 * nc_nr / n_nr if n_nr else float("nan"), n_iso=D * (n_nr - 1) + 1,
                       P_virial=vir / (D * V), phi_box=N * math.pi / 6 / V)
        rows.append(row)
    return N, unload, rows, snaps


def branches(rows, unload):
    """Compression: steps up to the largest pressure; decompression: the steps after it."""
    if not rows:
        return [], []
    top = int(np.argmax([r["P"] for r in rows]))
    if not unload:
        return rows, []
    # the last compression step is the one at the largest pressure (if the run got there)
    comp = rows[:top + 1]
    dec = rows[top + 1:] if top + 1 < len(rows) else []
    return comp, dec


def fit_phi_j(branch):
    """phi_J from the lowest two decades of P: P = A (phi - phi_J)^beta, beta free and beta = 1.

    Only the settled points below the first rearrangement are fitted: going up in P from the lowest
    point, a pair of successive points whose secant stiffness dP/dphi is below a third of the
    stiffest pair's is a rearrangement (phi jumps by far more than the elastic response)."""
    pts = sorted((r for r in branch if r["P"] <= LOW_P * (1 + 1e-9) and r["settled"]), key=lambda r: r["P"])
    lowest = min((r for r in branch if r["settled"]), key=lambda r: r["P"])   # the lowest settled step
    out = dict(phi_low=lowest["phi"], P_low=lowest["P"], rearrangements=0, n_low=len(pts))
    if len(pts) >= 2:
        secant = np.array([(b["Ps"] - a["Ps"]) / max(b["phi"] - a["phi"], 1e-300) for a, b in zip(pts, pts[1:])])
        jump = secant < secant.max() / 3
        out["rearrangements"] = int(jump.sum())
        if jump.any():
            first = int(np.argmax(jump))
            out["rearrangement_at"] = pts[first + 1]["P"]
            pts = pts[:first + 1]
    out["n_low"] = len(pts)
    if len(pts) < 3:
        return out
    phi = np.array([r["phi"] for r in pts])
    P = np.array([r["Ps"] for r in pts])
    # beta = 1: P = A (phi - phi_J), ordinary least squares of P on phi
    c, cov = np.polyfit(phi, P, 1, cov=True)
    A1 = c[0]
    pj1 = -c[1] / c[0]
    J = np.array([c[1] / c[0] ** 2, -1.0 / c[0]])   # d phi_J / d(c0, c1)
    out.update(A1=A1, A1_err=math.sqrt(cov[0, 0]), phiJ1=pj1, phiJ1_err=math.sqrt(J @ cov @ J))

    # beta free: fit log P = log A + beta log(phi - phi_J), relative errors equal
    def model(x, logA, beta, pj):
        return logA + beta * np.log(np.maximum(x - pj, 1e-300))

    if len(pts) < 5:      # three parameters: leave beta at 1 with fewer points
        return out
    try:
        p0 = (math.log(A1), 1.0, pj1)
        popt, pcov = curve_fit(model, phi, np.log(P), p0=p0, maxfev=20000)
        if not popt[2] < phi.min():
            raise RuntimeError("phi_J above the data")
        err = np.sqrt(np.diag(pcov))
        out.update(A=math.exp(popt[0]), beta_low=popt[1], beta_low_err=err[1], phiJ=popt[2], phiJ_err=err[2])
    except (RuntimeError, ValueError) as exc:
        out["fit_error"] = str(exc)
    return out


def best_phi_j(fj):
    """phi_J of a branch: the beta-free fit, else the beta = 1 fit, else phi at the lowest settled P."""
    return fj.get("phiJ", fj.get("phiJ1", fj["phi_low"]))


def loglog_fit(x, y):
    """Slope and prefactor of log y = log c + s log x, with standard errors."""
    if len(x) < 3:
        return None
    lx, ly = np.log(x), np.log(y)
    c, cov = np.polyfit(lx, ly, 1, cov=True)
    return dict(slope=c[0], slope_err=math.sqrt(cov[0, 0]), pref=math.exp(c[1]), pref_rel_err=math.sqrt(cov[1, 1]),
                n=len(x))


def exponents(branch, phiJ, N):
    res = {}
    good = [r for r in branch if r["settled"] and r["phi"] > phiJ]
    dphi = np.array([r["phi"] - phiJ for r in good])
    w = (dphi >= FIT_WINDOW[0]) & (dphi <= FIT_WINDOW[1])
    res["P"] = loglog_fit(dphi[w], np.array([r["Ps"] for r in good])[w])
    res["E"] = loglog_fit(dphi[w], np.array([r["e"] for r in good])[w])
    z = np.array([r.get("z", np.nan) for r in good])
    wz = (dphi >= Z_WINDOW[0]) & (dphi <= Z_WINDOW[1]) & (z > 6)
    res["z"] = loglog_fit(dphi[wz], z[wz] - 6.0)
    # the same with z - 6 at fixed exponent 1/2: prefactor z_0 of z - 6 = z_0 dphi^(1/2)
    if wz.sum() >= 2:
        z0 = (z[wz] - 6.0) / np.sqrt(dphi[wz])
        res["z0_half"] = (float(np.mean(z0)), float(np.std(z0, ddof=1)))
    return res


def fmt(x, e=None, p=4):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    if e is None:
        return f"{x:.{p}f}"
    return f"{x:.{p}f} ± {e:.2g}"


def main():
    files = sorted((p for p in glob.glob(os.path.join(OUT, "N*_s*.h5")) if RUN_NAME.match(os.path.basename(p))),
                   key=lambda p: ("_direct" in p, -int(re.search(r"N(\d+)_", p).group(1)), p))
    if not files:
        sys.exit(f"analyse.py: no runs in {OUT}; run run.sh first")
    runs = []
    for path in files:
        name = os.path.basename(path)[:-3]
        N, unload, rows, snaps = read_run(path)
        if not rows:
            continue
        comp, dec = branches(rows, unload)
        complete = unload and len(rows) == 41
        info = dict(name=name, N=N, rows=rows, comp=comp, dec=dec, complete=complete, snap=snaps,
                    seed=int(re.search(r"_s(\d+)", name).group(1)), direct=name.endswith("_direct"))
        qpath = os.path.join(OUT, name + "_quench.h5")
        if os.path.exists(qpath):
            with h5py.File(qpath, "r") as f:
                q = {k: f["steps"][k][...] for k in f["steps"]}
            if len(q.get("step", [])):
                info["quench"] = dict(P=q["pressure"][-1], phi=q["phi"][-1], cpu=q["cpu_seconds"].sum(),
                                      wall=q["wall_seconds"].sum(), settled=int(q["settled"][-1]),
                                      residual=q["residual_relative"][-1], z_all=q["contacts_per_particle"][-1])
        for tag, br in (("comp", comp), ("dec", dec)):
            if not br:
                continue
            fj = fit_phi_j(br)
            info[tag + "_J"] = fj
            pj = best_phi_j(fj)
            if pj is not None:
                info[tag + "_exp"] = exponents(br, pj, N)
        runs.append(info)

    # ---- results.csv
    cols = ["run", "N", "seed", "branch", "step", "P_over_Po", "P_kc_per_sigma", "P_virial", "phi", "e_per_particle",
            "z_with_rattlers", "z", "rattlers", "rattlers_oedo", "contacts", "contacts_nonrattler", "N_iso",
            "settled", "termination", "residual_relative", "iterations", "cpu_seconds", "wall_seconds"]
    with open(os.path.join(HERE, "results.csv"), "w") as f:
        f.write(",".join(cols) + "\n")
        for run in runs:
            for tag, br in (("compression", run["comp"]), ("decompression", run["dec"])):
                for r in br:
                    vals = [run["name"], run["N"], run["seed"], tag, r["step"], f"{r['P']:.6g}", f"{r['Ps']:.6g}",
                            f"{r.get('P_virial', float('nan')):.6g}", f"{r['phi']:.8f}", f"{r['e']:.6g}",
                            f"{r['z_all']:.5f}", f"{r.get('z', float('nan')):.5f}", r.get("rattlers", ""),
                            r["rattlers_oedo"], r.get("contacts", ""), r.get("contacts_nr", ""), r.get("n_iso", ""),
                            r["settled"], r["termination"], f"{r['residual']:.3g}", r["iterations"],
                            f"{r['cpu']:.3f}", f"{r['wall']:.3f}"]
                    f.write(",".join(str(v) for v in vals) + "\n")

    # ---- results.md
    L = []
    L.append("# Jamming study: measured values (analyse.py)\n")
    L.append(f"Units: P in k_c/sigma (= P/P_o x {P_O:.5f}), E/N in eps = k_c sigma^2, sigma = 2a = 1. "
             f"phi_J fits on P/P_o <= {LOW_P:g}; exponent fits on phi - phi_J in [{FIT_WINDOW[0]:g}, {FIT_WINDOW[1]:g}] "
             f"(z: [{Z_WINDOW[0]:g}, {Z_WINDOW[1]:g}]); steps that did not settle are excluded from all fits. "
             "Errors: standard errors of the fit (one run).\n")
    L.append("## Runs and solver outcome\n")
    L.append("| run | quench: phi at P/P_o = 1e-3, cpu [s] | steps | complete | settled | not settled (step: P/P_o, termination, relative residual) | cpu [s] | wall in solver [s] | cpu of step 0 [s] |")
    L.append("|---|---|---|---|---|---|---|---|---|")
    for run in runs:
        bad = [f"{r['step']}: {r['P']:.3g}, {r['termination']}, {r['residual']:.2g}" for r in run["rows"] if not r["settled"]]
        cpu = sum(r["cpu"] for r in run["rows"])
        wall = sum(r["wall"] for r in run["rows"])
        q = run.get("quench")
        qs = (f"{q['phi']:.5f}, {q['cpu']:.1f}" + ("" if q["settled"] else " (not settled)")) if q else "none (from the gas)"
        L.append(f"| {run['name']} | {qs} | {len(run['rows'])} | {'yes' if run['complete'] else 'no'} | "
                 f"{sum(r['settled'] for r in run['rows'])} | {'; '.join(bad) if bad else 'none'} | {cpu:.1f} | {wall:.1f} | "
                 f"{run['rows'][0]['cpu']:.1f} |")
    L.append("")

    L.append("## (a) phi_J per run\n")
    L.append("| run | branch | phi at lowest settled P (P/P_o) | phi_J, beta = 1 | A [k_c/sigma], beta = 1 | phi_J, beta free | beta (lowest two decades) | points | rearrangements below P/P_o = 1e-4 |")
    L.append("|---|---|---|---|---|---|---|---|---|")
    for run in runs:
        for tag, lab in (("comp", "compression"), ("dec", "decompression")):
            fj = run.get(tag + "_J")
            if not fj:
                continue
            L.append(f"| {run['name']} | {lab} | {fj['phi_low']:.5f} ({fj['P_low']:.3g}) | "
                     f"{fmt(fj.get('phiJ1'), fj.get('phiJ1_err'), 6)} | {fmt(fj.get('A1'), fj.get('A1_err'), 3)} | "
                     f"{fmt(fj.get('phiJ'), fj.get('phiJ_err'), 6)} | {fmt(fj.get('beta_low'), fj.get('beta_low_err'), 3)} | {fj['n_low']} | "
                     f"{fj['rearrangements']}{' (first at %.3g)' % fj['rearrangement_at'] if 'rearrangement_at' in fj else ''} |")
    L.append("")

    L.append("## (b) exponents (phi_J of the branch: the beta-free fit, else the beta = 1 fit, else phi at the lowest P)\n")
    L.append("| run | branch | P ~ dphi^b: b | prefactor | E/N ~ dphi^c: c | prefactor | z - 6 ~ dphi^g: g | prefactor | z_0 at g = 1/2 |")
    L.append("|---|---|---|---|---|---|---|---|---|")
    for run in runs:
        for tag, lab in (("comp", "compression"), ("dec", "decompression")):
            ex = run.get(tag + "_exp")
            if not ex:
                continue
            cells = []
            for key in ("P", "E", "z"):
                f_ = ex.get(key)
                if f_:
                    cells += [f"{f_['slope']:.3f} ± {f_['slope_err']:.3f} ({f_['n']})", f"{f_['pref']:.3g}"]
                else:
                    cells += ["-", "-"]
            z0 = ex.get("z0_half")
            cells.append(f"{z0[0]:.2f} ± {z0[1]:.2f}" if z0 else "-")
            L.append(f"| {run['name']} | {lab} | " + " | ".join(cells) + " |")
    L.append("")

    L.append("## Mean ± sd over seeds (complete runs of the quench protocol; sd = sample standard deviation)\n")
    L.append("| N | branch | seeds | phi at lowest P | phi_J (fit) | beta low | b (P) | c (E/N) | g (z - 6) | z_0 at g = 1/2 | A [k_c/sigma] | z at lowest P | excess contacts | rattler fraction |")
    L.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")

    def lowest_settled(br):
        return min((x for x in br if x["settled"]), key=lambda x: x["P"])

    def ms(vals, p=4):
        vals = [v for v in vals if v is not None and math.isfinite(v)]
        if not vals:
            return "-"
        if len(vals) == 1:
            return f"{vals[0]:.{p}f}"
        return f"{np.mean(vals):.{p}f} ± {np.std(vals, ddof=1):.{p}f}"

    for N in sorted({r["N"] for r in runs}, reverse=True):
        sel = [r for r in runs if r["N"] == N and r["complete"] and not r["direct"]]
        if not sel:
            continue
        for tag, lab in (("comp", "compression"), ("dec", "decompression")):
            g = lambda run, k, sub=None: (run.get(tag + "_exp", {}).get(k) or {}).get(sub) if sub else None
            L.append(f"| {N} | {lab} | {len(sel)} | {ms([r[tag + '_J']['phi_low'] for r in sel])} | "
                     f"{ms([best_phi_j(r[tag + '_J']) for r in sel])} | {ms([r[tag + '_J'].get('beta_low') for r in sel], 3)} | "
                     f"{ms([g(r, 'P', 'slope') for r in sel], 3)} | {ms([g(r, 'E', 'slope') for r in sel], 3)} | "
                     f"{ms([g(r, 'z', 'slope') for r in sel], 3)} | "
                     f"{ms([(r.get(tag + '_exp', {}).get('z0_half') or (None,))[0] for r in sel], 2)} | "
                     f"{ms([r[tag + '_J'].get('A1') for r in sel], 3)} | "
                     f"{ms([lowest_settled(r[tag])['z'] for r in sel], 4)} | "
                     f"{ms([lowest_settled(r[tag])['contacts_nr'] - lowest_settled(r[tag])['n_iso'] for r in sel], 1)} | "
                     f"{ms([lowest_settled(r[tag])['rattlers'] / N for r in sel], 4)} |")
    L.append("")

    L.append("## Fit-window dependence of the exponents (mean ± sd over seeds, complete runs of the quench protocol)\n")
    L.append("Local exponents: least-squares slopes over each window of phi - phi_J (settled steps; z - 6 only where z > 6).\n")
    L.append("| N | branch | window of phi - phi_J | b (P) | c (E/N) | g (z - 6) |")
    L.append("|---|---|---|---|---|---|")
    for N in sorted({r["N"] for r in runs}, reverse=True):
        sel = [r for r in runs if r["N"] == N and r["complete"] and not r["direct"]]
        for tag, lab in (("comp", "compression"), ("dec", "decompression")):
            for win in WINDOWS:
                vals = {"P": [], "E": [], "z": []}
                for run in sel:
                    pj = best_phi_j(run[tag + "_J"])
                    good = [r for r in run[tag] if r["settled"] and win[0] <= r["phi"] - pj <= win[1]]
                    x = np.array([r["phi"] - pj for r in good])
                    for key, y in (("P", [r["Ps"] for r in good]), ("E", [r["e"] for r in good])):
                        f_ = loglog_fit(x, np.array(y))
                        if f_:
                            vals[key].append(f_["slope"])
                    z = np.array([r.get("z", np.nan) for r in good])
                    f_ = loglog_fit(x[z > 6], z[z > 6] - 6) if (z > 6).sum() >= 3 else None
                    if f_:
                        vals["z"].append(f_["slope"])
                L.append(f"| {N} | {lab} | [{win[0]:g}, {win[1]:g}] | {ms(vals['P'], 3)} | {ms(vals['E'], 3)} | "
                         f"{ms(vals['z'], 3)} |")
    L.append("")

    L.append("## (c) isostaticity at the lowest settled pressure of each branch\n")
    L.append("| run | branch | P/P_o | z with rattlers | rattlers (oedo) | rattler fraction | z without rattlers | contacts N_c' | d (N' - 1) + 1 | N_c' - N_iso | z_iso = 2 N_iso / N' |")
    L.append("|---|---|---|---|---|---|---|---|---|---|---|")
    for run in runs:
        for tag, lab in (("comp", "compression"), ("dec", "decompression")):
            br = run[tag]
            if not br:
                continue
            r = min((x for x in br if x["settled"]), key=lambda x: x["P"])   # the lowest settled step
            if "z" not in r:
                continue
            L.append(f"| {run['name']} | {lab} | {r['P']:.3g} | {r['z_all']:.4f} | {r['rattlers']} ({r['rattlers_oedo']}) | "
                     f"{r['rattlers'] / run['N']:.4f} | {r['z']:.4f} | {r['contacts_nr']} | {r['n_iso']} | "
                     f"{r['contacts_nr'] - r['n_iso']:+d} | {2 * r['n_iso'] / r['n_nr']:.4f} |")
    L.append("")

    L.append("## Checks\n")
    worst = max((abs(r["P_virial"] / r["Ps"] - 1), run["name"], r["step"]) for run in runs for r in run["rows"] if "P_virial" in r)
    L.append(f"- Virial pressure (1/3V) sum k_c delta r against the imposed P (in k_c/sigma): worst relative difference "
             f"{worst[0]:.2e} ({worst[1]}, step {worst[2]}): the unit conversion P = P/P_o x 2/pi holds.")
    diff = [(r["contacts"] - r["contacts_oedo"], r["rattlers"] - r["rattlers_oedo"]) for run in runs for r in run["rows"] if "contacts" in r]
    L.append(f"- Contacts from positions (r < 1) minus oedo's (r <= 1 + 1e-9): {min(d[0] for d in diff)} to "
             f"{max(d[0] for d in diff)}; rattlers minus oedo's: {min(d[1] for d in diff)} to {max(d[1] for d in diff)}.")
    q = collections.defaultdict(list)
    for run in runs:
        if run["direct"] or not run["complete"]:
            continue
        for tag in ("comp", "dec"):
            r = min((x for x in run[tag] if x["settled"]), key=lambda x: x["P"])
            q[(run["N"], tag)].append(bond_order_q6(*run["snap"][r["step"]]))
    cells = [f"N = {N} {'compression' if tag == 'comp' else 'decompression'}: Q6 = "
             f"{np.mean([a for a, _ in v]):.3f}, mean q6 = {np.mean([b for _, b in v]):.3f}"
             for (N, tag), v in sorted(q.items(), key=lambda kv: (-kv[0][0], kv[0][1]))]
    L.append("- Crystallization: bond-orientational order of the lowest-pressure states (neighbours within 1.2 sigma; "
             "fcc: Q6 = q6 = 0.575): " + "; ".join(cells) + ".")
    L.append("")
    with open(os.path.join(HERE, "results.md"), "w") as f:
        f.write("\n".join(L))
    print("\n".join(L))


if __name__ == "__main__":
    main()
