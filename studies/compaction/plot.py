#!/usr/bin/env python3
"""Compaction figures from out/<case>.h5, or results.csv for cases without a file: fig8_pressure_phi.png (P against phi, log-log, every
fragility, with the paper's slopes 4.4 and 1.7 for reference), fig9_breakage.png (bonds broken per
step and bonds per sphere against P), fig5_independence.png (E_d/E_o = 1 at two N and three n_t),
slab_vs_piston.png, core_stiffness.png. Run: /usr/bin/python3 studies/compaction/plot.py
"""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from analyse import all_cases

HERE = os.path.dirname(os.path.abspath(__file__))


def cases(prefix):
    """out/<case>.h5 where it is there, else the case's committed rows of results.csv."""
    return all_cases(prefix)


def fragility(name):
    return float(name.split("_Ed")[1].split("_")[0])


def variant(name):
    """What a case changes besides E_d/E_o and the seed: 'cap40' (solver.max_passes = 40), 'c1'
    (c_core = 1), or ''."""
    return " ".join(name.split("_")[2:-1])


# Cases that answer another question than Fig. 8's (a solver or model check of one of its curves).
NOT_IN_FIG8 = {"fig8_Ed9_c1_s1", "fig8_Ed9_c10_s1"}


def reference_slopes(ax, phi0, p0):
    for n, style in [(4.4, ":"), (1.7, "--")]:
        phi = np.array([phi0, phi0 * 10 ** (1.0 / n)])  # one decade of P
        ax.plot(phi, p0 * (phi / phi0) ** n, "k" + style, lw=1, label=f"slope {n} (paper)")


def fig8():
    data = {k: v for k, v in cases("fig8_").items() if k not in NOT_IN_FIG8}
    if not data:
        return
    fig, ax = plt.subplots(figsize=(6.5, 5))
    colours = {0.04: "tab:red", 4: "tab:orange", 9: "tab:green", 360: "tab:blue", 10000: "tab:purple"}
    for name, d in sorted(data.items(), key=lambda kv: (fragility(kv[0]), kv[0])):
        e = fragility(name)
        seed = name.rsplit("_s", 1)[1]
        extra = f" ({variant(name)})" if variant(name) else ""
        # The 0.04 run with 500 passes per step stops at P/P_o = 1 (README): thin, behind the capped one.
        thin = e == 0.04 and not variant(name)
        # c_core = 1 (the E_d/E_o = 1e4 runs made before c_core = 10 converged): faint, open markers.
        faint = thin or variant(name) == "c1"
        ax.loglog(d["phi"], d["pressure"], "o-" if seed == "1" else "s--", ms=1.5 if thin else 2.5,
                  lw=0.6 if faint else 1, alpha=0.4 if faint else 1.0, color=colours.get(e, "grey"),
                  mfc="none" if variant(name) == "c1" else None,
                  label=f"E_d/E_o = {e:g}{extra}, seed {seed}")
    reference_slopes(ax, 0.3, 0.1)
    ax.set_xlim(0.12, 0.8)
    ax.set_xlabel("phi")
    ax.set_ylabel("P / P_o")
    ax.set_title("Fig. 8 analogue: N = 500, n_t = 200, Newton to 1e-10")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(HERE, "fig8_pressure_phi.png"), dpi=130)


def fig9():
    data = cases("fig8_")
    if not data:
        return
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    for name, d in sorted(data.items(), key=lambda kv: fragility(kv[0])):
        if not name.endswith("_s1") or name in NOT_IN_FIG8:
            continue
        label = f"E_d/E_o = {fragility(name):g}" + (f" ({variant(name)})" if variant(name) else "")
        a.semilogx(d["pressure"], d["bonds_broken"] / d["N"], "o-", ms=2.5, lw=1, label=label)
        b.semilogx(d["pressure"], d["bonds"] / d["N"], "o-", ms=2.5, lw=1, label=label)
    a.set_xlabel("P / P_o")
    a.set_ylabel("bonds broken per sphere at this step")
    b.set_xlabel("P / P_o")
    b.set_ylabel("bonds per sphere")
    a.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(HERE, "fig9_breakage.png"), dpi=130)


def pressure_against_phi(curves, title, filename):
    """One log-log P(phi) figure; curves: (label, case data) pairs."""
    fig, ax = plt.subplots(figsize=(6.5, 5))
    for label, d in curves:
        ax.loglog(d["phi"], d["pressure"], "o-", ms=2.5, lw=1, label=label)
    ax.set_xlabel("phi")
    ax.set_ylabel("P / P_o")
    ax.set_title(title)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(HERE, filename), dpi=130)


def fig5():
    data = cases("fig5_")
    if data:
        pressure_against_phi([(name.replace("fig5_", ""), d) for name, d in data.items()],
                             "Fig. 5 analogue: E_d/E_o = 1", "fig5_independence.png")


def slab():
    data = cases("slab_") | cases("fig8_Ed9_s1")
    if len(data) >= 2:
        pressure_against_phi(
            [(("slab loading (paper)" if name.startswith("slab") else "pistons (oedo default)") + ", E_d/E_o = 9" +
              (f" ({variant(name)})" if variant(name) else ""), d)
             for name, d in data.items()],
            "Slab against piston loading", "slab_vs_piston.png")


def core_stiffness():
    # fig8_Ed9_c10_s1 is fig8_Ed9_s1 rerun with the build of fig8_Ed9_c1_s1 (same c_core = 10).
    labels = {"fig8_Ed9_s1": "c_core = 10 (session-2 build)", "fig8_Ed9_c10_s1": "c_core = 10 (session-5 build)",
              "fig8_Ed9_c1_s1": "c_core = 1 (session-5 build)"}
    data = {}
    for name in labels:
        data |= cases(name)
    if "fig8_Ed9_c1_s1" in data:
        pressure_against_phi([(labels[name], d) for name, d in data.items()],
                             "Core stiffness, E_d/E_o = 9, seed 1", "core_stiffness.png")


if __name__ == "__main__":
    fig8()
    fig9()
    fig5()
    core_stiffness()
    slab()
