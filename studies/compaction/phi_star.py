#!/usr/bin/env python3
"""The limit phi* (the paper's Fig. 10) and the form of its Fig. 11, for oedo's complete runs.

What the paper does (Sec. VI E): phi* is not fitted. Fig. 10 shows P against phi (linear axes,
0.55 < phi < 0.75) for every run "for which a limit value of phi was detected", and "the average
value of the limit value is found equal to phi* = 0.643". Fig. 11 then plots (P/P_o) / phi^1.7
against phi* - phi (log-log, phi* = 0.643 fixed) and reads lines of slope -1/2 near phi*:
Eq. (10), P/P_o ~ phi^1.7 / sqrt(phi* - phi), "just indicative considering the small number of
reliable points".

Here, per complete case (out/<case>.done):
  limit value   phi at the last pressure (P/P_o = 10^4), as the paper; the change over the last
                decade says how flat the plateau is; the mean and spread over cases as the paper's
                average
  approach fit  phi = phi* - B P^-q over P/P_o >= 10, 100, 1000 (least squares of phi, standard
                errors from the covariance scaled by the residuals; Eq. (10) means q = 2)
  Eq. (10) fit  ln P = c + 1.7 ln phi - m ln(phi* - phi), m = 1/2 fixed and m free, P/P_o >= 10
  Fig. 11 slope d ln(P / phi^1.7) / d ln(phi* - phi) over P/P_o in [10, 1000], phi* of the P >= 100 fit
each with oedo's nominal phi and with the overlap-corrected (union) phi of volume.measures; the
limit table also has the paper's column height (sphere extent, slab loading) and the bulk (middle
half), and the bulk with the spheres shrunk to the closest approach 2a - a/10 (no overlap left).

The limit table and order_q6.png also give the bond-orientational order Q6 (studies/lib/bond_order.py):
a run that orders packs beyond random close packing.

Writes fig10_phi_star.png, fig11_form.png, order_q6.png and prints the tables (structure.py puts them into
structure.md). The per-step measures of every case are kept in phi_star_series.csv (committed):
out/ is not, and a case whose file is gone keeps its committed series there, so a rerun on a new
machine redraws every case. Run: /usr/bin/python3 studies/compaction/phi_star.py
"""
import csv
import os
import sys
import warnings

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from scipy.optimize import curve_fit

from volume import DELTA_MAX, HERE, A_RADIUS, complete_cases, measures, read_snapshots

sys.path.insert(0, os.path.join(HERE, "..", "lib"))
from bond_order import piston_q6  # noqa: E402

PAPER_PHI_STAR = 0.643
CASE_PREFIXES = ("fig8_", "fig5_")
# Reruns of fig8_Ed9_s1 that check the core stiffness (README): the same sediment, not another run.
CHECK_CASES = ("fig8_Ed9_c1_s1", "fig8_Ed9_c10_s1")
SHRINK = (1.0 - DELTA_MAX) ** 3  # volume factor of spheres shrunk from 2a = 1 to 2a - a/10 = 0.95
VARIANTS = {"nominal": "nominal (oedo /steps)", "union": "union (lenses, piston caps removed)",
            "extent": "paper's H (sphere extent)", "union_extent": "union, paper's H",
            "bulk": "bulk middle half", "bulk_union": "bulk middle half, union"}


SERIES_CSV = os.path.join(HERE, "phi_star_series.csv")
SERIES_KEYS = ("pressure",) + tuple(VARIANTS) + ("mean_overlap", "frac_at_limit", "Q6")
FCC_Q6 = 0.575
ORDERED_Q6 = 0.3  # the starts sit at 0.03-0.05, the jamming study's random packings at 0.04-0.14

# "A limit detected" (README): phi changes by less than this over the last decade of P.
LIMIT_CHANGE = 0.01


def case_series(name):
    """Per step snapshot (index >= 1): pressure and every measure of volume.measures."""
    snaps = read_snapshots(name)[1:]
    rows = [measures(s) for s in snaps]
    out = {k: np.array([r[k] for r in rows]) for k in rows[0]}
    out["Q6"] = np.array([piston_q6(s["position"], s["box"]) for s in snaps])
    # The snapshot phi attribute is oedo's nominal phi: a consistency check of measures().
    phi_attr = np.array([s["phi"] for s in snaps])
    assert np.allclose(out["nominal"], phi_attr, rtol=1e-9), name
    return {k: out[k] for k in SERIES_KEYS}


def committed_series():
    """The series of phi_star_series.csv, by case (empty if there is none)."""
    if not os.path.exists(SERIES_CSV):
        return {}
    rows = {}
    with open(SERIES_CSV, newline="") as f:
        for row in csv.DictReader(f):
            rows.setdefault(row["case"], []).append(row)
    # A column added after a case's run file was gone is NaN for it.
    return {name: {k: np.array([float(r.get(k) or "nan") for r in rs]) for k in SERIES_KEYS}
            for name, rs in rows.items()}


def write_series(series):
    with open(SERIES_CSV, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(("case",) + SERIES_KEYS)
        for name in sorted(series):
            d = series[name]
            for i in range(len(d["pressure"])):
                w.writerow((name,) + tuple(repr(float(d[k][i])) for k in SERIES_KEYS))


def wanted(name):
    return name.startswith(CASE_PREFIXES) and name not in CHECK_CASES


def fit_approach(p, phi, p_lo):
    sel = p >= p_lo
    x, y = p[sel], phi[sel]
    if len(x) < 5:
        return None
    f = lambda P, s, b, q: s - b * P ** (-q)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        popt, pcov = curve_fit(f, x, y, p0=[y[-1] + 1e-3, (y[-1] - y[0]) * x[0], 1.0], maxfev=20000)
    res = y - f(x, *popt)
    se = np.sqrt(np.diag(pcov))
    corr = pcov / np.outer(se, se)
    return dict(phi_star=popt[0], se=se[0], B=popt[1], q=popt[2], q_se=se[2], rms=np.sqrt(np.mean(res ** 2)),
                n=len(x), p_lo=p_lo, corr_phi_q=corr[0, 2])


def fit_eq10(p, phi, p_lo, free_m):
    sel = p >= p_lo
    x, y = phi[sel], np.log(p[sel])
    if len(x) < 5:
        return None
    top = x.max()
    if free_m:
        f = lambda ph, c, s, m: c + 1.7 * np.log(ph) - m * np.log(s - ph)
        p0, lo, hi = [0.0, top + 1e-3, 0.5], [-np.inf, top + 1e-12, 0.0], [np.inf, 1.0, 10.0]
    else:
        f = lambda ph, c, s: c + 1.7 * np.log(ph) - 0.5 * np.log(s - ph)
        p0, lo, hi = [0.0, top + 1e-3], [-np.inf, top + 1e-12], [np.inf, 1.0]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        popt, pcov = curve_fit(f, x, y, p0=p0, bounds=(lo, hi), maxfev=20000)
    res = y - f(x, *popt)
    se = np.sqrt(np.diag(pcov))
    return dict(phi_star=popt[1], se=se[1], m=popt[2] if free_m else 0.5, m_se=se[2] if free_m else 0.0,
                rms=np.sqrt(np.mean(res ** 2)), n=len(x))


def fig11_slope(p, phi, phi_star, lo=10.0, hi=1000.0):
    """Least-squares slope of ln((P/P_o) / phi^1.7) against ln(phi* - phi) for lo <= P/P_o <= hi, phi* fixed
    (its own uncertainty is not propagated). Eq. (10) says -1/2."""
    sel = (p >= lo) & (p <= hi) & (phi < phi_star)
    x, y = np.log(phi_star - phi[sel]), np.log(p[sel] / phi[sel] ** 1.7)
    a = np.vstack([x, np.ones_like(x)]).T
    coef, *_ = np.linalg.lstsq(a, y, rcond=None)
    res = y - a @ coef
    se = np.sqrt(res @ res / (len(x) - 2) / ((x - x.mean()) ** 2).sum())
    return coef[0], se, len(x)


def fmt(v, e, digits=4):
    if not np.isfinite(e) or e > 1:
        return f"{v:.{digits}f} (± undetermined)"
    return f"{v:.{digits}f} ± {e:.{digits}f}"


def last_decade_change(d, v):
    """How much phi (definition v) changed over the last decade of P of one case's series."""
    k10 = int(np.argmin(np.abs(np.log(d["pressure"]) - np.log(d["pressure"][-1] / 10))))
    return d[v][-1] - d[v][k10]


def tables(series):
    names = list(series)
    out = ["Limit values (the paper's procedure: phi at the largest pressure, here P/P_o = 10^4); in brackets "
           "the change over the last decade of P:\n",
           "| case | " + " | ".join(VARIANTS.values()) + " | bulk shrunk to 2a - a/10 | mean overlap / (a/10) | "
           "pairs at the limit | Q6 (fcc 0.575) |", "|---|" + "---|" * (len(VARIANTS) + 4)]
    lim = {v: [] for v in VARIANTS}
    q6 = []
    for name in names:
        d = series[name]
        q6.append(d["Q6"][-1])
        cells = []
        for v in VARIANTS:
            lim[v].append(d[v][-1])
            cells.append(f"{d[v][-1]:.4f} ({last_decade_change(d, v):+.4f})")
        out.append(f"| {name} | " + " | ".join(cells) + f" | {d['bulk'][-1] * SHRINK:.4f} | "
                   f"{d['mean_overlap'][-1] / DELTA_MAX:.2f} | {d['frac_at_limit'][-1]:.2f} | {d['Q6'][-1]:.3f} |")
    with_limit = ["N256" not in n and last_decade_change(series[n], "nominal") < LIMIT_CHANGE for n in names]
    for label, keep in [("mean ± sd, all cases", [True] * len(names)),
                        ("mean ± sd, N >= 500", ["N256" not in n for n in names]),
                        ("mean ± sd, N >= 500 with a limit (nominal phi changes by < 0.01 over the last decade)", with_limit),
                        ("the same without E_d/E_o = 0.04",
                         [w and "Ed0.04" not in n for w, n in zip(with_limit, names)])]:
        keep = np.array(keep)
        if keep.sum() < 1:
            continue
        cells = [f"{np.mean(np.array(lim[v])[keep]):.4f} ± {np.std(np.array(lim[v])[keep], ddof=1) if keep.sum() > 1 else np.nan:.4f}"
                 for v in VARIANTS]
        b = np.array(lim["bulk"])[keep] * SHRINK
        out.append(f"| **{label}** ({keep.sum()}) | " + " | ".join(cells) +
                   f" | {b.mean():.4f} ± {b.std(ddof=1) if len(b) > 1 else np.nan:.4f} | | | "
                   f"{np.mean(np.array(q6)[keep]):.3f} ± {np.std(np.array(q6)[keep], ddof=1) if keep.sum() > 1 else np.nan:.3f} |")
    out.append(f"| paper (slab loading: H from the sphere extent, nominal volumes) | | | {PAPER_PHI_STAR} | | | | | | | |")
    out.append("")
    q6, shrunk = np.array(q6), np.array(lim["bulk"]) * SHRINK
    if len(q6) > 2 and np.all(np.isfinite(q6)):
        ordered = q6 >= ORDERED_Q6
        groups = [f"{label}: {g.sum()} runs, {shrunk[g].mean():.4f} ± {shrunk[g].std(ddof=1):.4f} "
                  f"({shrunk[g].min():.4f}-{shrunk[g].max():.4f})"
                  for label, g in ((f"Q6 < {ORDERED_Q6}", ~ordered), (f"Q6 >= {ORDERED_Q6}", ordered)) if g.sum() > 1]
        out.append(f"Order against density at 10^4, all cases: correlation of Q6 with the bulk packing of spheres "
                   f"shrunk to 2a - a/10 r = {np.corrcoef(q6, shrunk)[0, 1]:.3f}; that packing, mean ± sd (range): "
                   + "; ".join(groups) + ".\n")
    out.append("Fits (least squares; ± is the standard error of the fit, not the seed-to-seed scatter; "
               "n = points used, every pressure P/P_o >= P_lo up to 10^4):\n")
    out.append("| case | phi | approach fit, P_lo = 10: phi* ; q | P_lo = 100: phi* ; q | P_lo = 1000: phi* ; q ; "
               "corr(phi*, q) | rms [phi] (10 / 100 / 1000) | Eq. (10), m = 1/2, P_lo = 10: phi* - max phi ; "
               "rms [ln P] | Eq. (10), m free, P_lo = 10: phi* - max phi ; m ; rms [ln P] | "
               "Fig. 11 slope, P/P_o in [10, 1000], phi* of P_lo = 100 |")
    out.append("|---|---|---|---|---|---|---|---|---|")
    fits = {}
    for name in names:
        d = series[name]
        for v in ("nominal", "union"):
            a10 = fit_approach(d["pressure"], d[v], 10.0)
            a100 = fit_approach(d["pressure"], d[v], 100.0)
            a1000 = fit_approach(d["pressure"], d[v], 1000.0)
            e_half = fit_eq10(d["pressure"], d[v], 10.0, False)
            e_free = fit_eq10(d["pressure"], d[v], 10.0, True)
            fits[(name, v)] = dict(a10=a10, a100=a100, a1000=a1000, e_half=e_half, e_free=e_free)
            top = d[v][d["pressure"] >= 10.0].max()
            sl = fig11_slope(d["pressure"], d[v], a100["phi_star"])
            fits[(name, v)]["slope"] = sl
            out.append(
                f"| {name} | {v} | {fmt(a10['phi_star'], a10['se'])} ; {a10['q']:.2f} ± {a10['q_se']:.2f} (n={a10['n']}) | "
                f"{fmt(a100['phi_star'], a100['se'])} ; {a100['q']:.2f} ± {a100['q_se']:.2f} (n={a100['n']}) | "
                f"{fmt(a1000['phi_star'], a1000['se'])} ; {a1000['q']:.2f} ± {a1000['q_se']:.2f} ; "
                f"{a1000['corr_phi_q']:.2f} (n={a1000['n']}) | "
                f"{a10['rms']:.1e} / {a100['rms']:.1e} / {a1000['rms']:.1e} | "
                f"{e_half['phi_star'] - top:.1e} ± {e_half['se']:.1e} ; {e_half['rms']:.2f} | "
                f"{e_free['phi_star'] - top:.1e} ± {e_free['se']:.1e} ; {e_free['m']:.2f} ± {e_free['m_se']:.2f} ; "
                f"{e_free['rms']:.2f} | {sl[0]:.2f} ± {sl[1]:.2f} (n={sl[2]}) |")
    big = [n for n in names if "N256" not in n]
    if len(big) > 1:
        out.append("")
        for v in ("nominal", "union"):
            # Only the runs with a limit ("detected": phi changed by less than 0.01 over the last
            # decade of P, README): one that still compacts fits phi* of 1 to 180.
            limited = [n for n in big if last_decade_change(series[n], v) < LIMIT_CHANGE]
            if len(limited) < 2:
                continue
            s = np.array([fits[(n, v)]["a100"]["phi_star"] for n in limited])
            q = np.array([fits[(n, v)]["a100"]["q"] for n in limited])
            out.append(f"Approach fit P_lo = 100, {v} phi, mean ± sd over the {len(limited)} of the {len(big)} cases "
                       f"with N >= 500 that reach a limit (phi changes by less than 0.01 over the last decade): "
                       f"phi* = {s.mean():.4f} ± {s.std(ddof=1):.4f}, q = {q.mean():.2f} ± {q.std(ddof=1):.2f}.")
    return "\n".join(out) + "\n", fits


def fig10(series):
    fig, axes = plt.subplots(1, 3, figsize=(15, 5), sharey=True)
    for ax, v in zip(axes, ("nominal", "union", "union_extent")):
        lims = []
        for name, d in series.items():
            ax.plot(d[v], d["pressure"], "o-", ms=2.5, lw=0.8, label=name)
            lims.append(d[v][-1])
        ax.axvline(PAPER_PHI_STAR, color="k", lw=1.5, label=f"paper phi* = {PAPER_PHI_STAR}")
        ax.axvline(np.mean(lims), color="tab:red", lw=1, ls="--", label=f"oedo mean limit {np.mean(lims):.3f}")
        ax.set_xlim(0.55, 0.75)
        ax.set_ylim(0, 10000 * 1.05)
        ax.set_xlabel(f"phi: {VARIANTS[v]}")
        ax.set_title({"nominal": "oedo's phi (nominal volumes)", "union": "overlap-corrected (true union volume)",
                      "union_extent": "corrected, H from the sphere extent (paper's slab)"}[v], fontsize=9)
    axes[0].set_ylabel("P / P_o")
    axes[0].legend(fontsize=6, loc="upper left")
    axes[1].legend(handles=axes[1].get_lines()[-2:], fontsize=7, loc="upper left")
    axes[2].legend(handles=axes[2].get_lines()[-2:], fontsize=7, loc="upper left")
    fig.suptitle("Fig. 10 analogue: the final compaction stages, linear axes, 0.55 < phi < 0.75", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(HERE, "fig10_phi_star.png"), dpi=130)
    plt.close(fig)


def fig11(series, fits):
    fig, axes = plt.subplots(1, 3, figsize=(15, 5))
    panels = [("nominal", None, f"phi* = {PAPER_PHI_STAR} (paper), oedo nominal phi: only phi < phi*"),
              ("nominal", "a100", "phi* of each case (approach fit, P >= 100), nominal phi; runs without a limit left out"),
              ("union", "a100", "phi* of each case (approach fit, P >= 100), overlap-corrected phi; the same")]
    for ax, (v, key, title) in zip(axes, panels):
        for i, (name, d) in enumerate(series.items()):
            s = PAPER_PHI_STAR if key is None else fits[(name, v)][key]["phi_star"]
            if key is not None and not s < 1.0:  # the fit found no limit (the run still compacts)
                continue
            gap = s - d[v]
            ok = gap > 0
            # One colour per case in every panel, though some panels leave cases out.
            ax.loglog(gap[ok], d["pressure"][ok] / d[v][ok] ** 1.7, "o-", ms=2.5, lw=0.8, label=name,
                      color=f"C{i % 10}", marker="os^"[i // 10 % 3])
        x0 = np.array([1e-4, 1e-1]) if key else np.array([1e-2, 0.5])
        for slope, style in ((-0.5, "k--"), (-1.0, "k:")):
            ax.loglog(x0, 30 * (x0 / x0[-1]) ** slope, style, lw=1, label=f"slope {slope:g}")
        ax.set_xlabel("phi* - phi")
        ax.set_ylabel("(P / P_o) / phi^1.7")
        ax.set_title(title, fontsize=8)
    axes[0].legend(fontsize=6)
    fig.suptitle("Fig. 11 analogue (paper: lines of slope -1/2, Eq. (10) P/P_o ~ phi^1.7 / sqrt(phi* - phi))",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(HERE, "fig11_form.png"), dpi=130)
    plt.close(fig)


def order_figure(series):
    """Q6 against P per case: where a compaction orders (fcc 0.575; disordered about 0.05 here)."""
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    for i, (name, d) in enumerate(series.items()):
        style = dict(ms=2.5, lw=0.8, label=name, color=f"C{i % 10}", marker="os^"[i // 10 % 3])
        axes[0].semilogx(d["pressure"], d["Q6"], **style)
        axes[1].plot(d["nominal"], d["Q6"], **style)
    for ax in axes:
        ax.axhline(FCC_Q6, color="k", lw=1, ls="--", label="fcc")
        ax.set_ylabel("Q6 (neighbours within 1.2 (2a))")
        ax.set_ylim(0, 0.6)
    axes[0].set_xlabel("P / P_o")
    axes[1].set_xlabel("phi (nominal)")
    axes[1].set_xlim(0.5, 0.76)
    axes[0].legend(fontsize=6, loc="upper left")
    fig.suptitle("Bond-orientational order along the compactions (Steinhardt Q6)", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(HERE, "order_q6.png"), dpi=130)
    plt.close(fig)


def main():
    series = {n: d for n, d in committed_series().items() if wanted(n)}
    from_files = [n for n in complete_cases() if wanted(n)]
    for n in from_files:
        series[n] = case_series(n)
    write_series(series)
    series = {n: series[n] for n in sorted(series)}
    names = list(series)
    print("from out/:", ", ".join(from_files) or "none", "; from phi_star_series.csv:",
          ", ".join(n for n in names if n not in from_files) or "none")
    if not series:
        print("no complete case")
        return "", []
    text, fits = tables(series)
    fig10(series)
    fig11(series, fits)
    order_figure(series)
    print("cases:", ", ".join(names))
    print(text)
    return text, names


if __name__ == "__main__":
    main()
