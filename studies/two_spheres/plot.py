#!/usr/bin/python3
"""Figures and the results table of the two-sphere study, from the CSVs run.sh writes into out/.

Units (MODEL.md): lengths in 2a = 1, forces in k l_o = pi a^2 P_o (so a force is also the pressure
P/P_o it balances on one sphere), energies in E_o = k l_o^2 / 2.
"""
import csv
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

HERE = Path(__file__).resolve().parent
OUT = HERE / "out"
A, K, L_O = 0.5, 1.0, 0.5  # radius, spring stiffness, rest length (the scene's defaults)
FRAGILITIES = ["0.04", "1", "4", "9", "100", "360"]


def read(name):
    """A CSV of out/ as a dict of numpy columns (numbers where they parse)."""
    with open(OUT / name) as f:
        rows = list(csv.DictReader(f))
    cols = {}
    for key in rows[0]:
        values = [r[key] for r in rows]
        try:
            cols[key] = np.array([float(v) for v in values])
        except ValueError:
            cols[key] = np.array(values)
    return cols


def commands():
    """name -> (command, wall seconds), as run.sh logged them."""
    with open(OUT / "commands.tsv") as f:
        return {r["name"]: (r["command"], float(r["seconds"])) for r in csv.DictReader(f, delimiter="\t")}


def k_o(n_t, l_a):
    """The paper's bundle stiffness K_o = k n_t l_a / 4a."""
    return K * n_t * l_a / (4 * A)


def paper_law(d, n_t=200, l_a=0.5, l_max=2.0):
    """Paper Fig. 3 in k l_o: F = K_o (l_E - gap) up to l_U = 2a + l_max - l_a (nan beyond)."""
    gap = d - 2 * A
    f = k_o(n_t, l_a) * ((L_O - l_a / 2) - gap) / (K * L_O)
    return np.where(d <= 2 * A + l_max - l_a, f, np.nan)


def continuum_law(d, n_t=200, l_a=0.5, l_max=2.0):
    """The same idealization carried through the breaking (this study, not the paper's figure):
    bonds at surface separation h uniform in [0, l_a] along the axis, each alive while
    gap + h <= l_max. Its maximum is the paper's F_max, in both the usual and the fragile case."""
    gap = d - 2 * A
    s = np.clip(l_max - gap, 0.0, l_a)  # the intact range of h
    force = -(k_o(n_t, l_a) / l_a) * ((gap - L_O) * s + s * s / 2)
    return force / (K * L_O)


def fmax_paper(x, l_a=0.5):
    """F_max / (K_o l_o) of the paper: usual case x > (l_a/l_o)^2, fragile case below."""
    x = np.asarray(x, dtype=float)
    return np.where(x > (l_a / L_O) ** 2, np.sqrt(x) - l_a / (2 * L_O), x * L_O / (2 * l_a))


def fmax_discrete(x, n=50, l_a=0.5, samples=4000, seed=1):
    """F_max / (K_o l_o) of the paper's one-dimensional idealization with n discrete bonds (h
    uniform in [0, l_a], axial): the peak is just before a break, when the bond with the k-th
    smallest h reaches l_max and all bonds with smaller h still hold. Mean and sd over samples."""
    l_max = L_O * (1 + math.sqrt(x))
    h = np.sort(np.random.default_rng(seed).uniform(0, l_a, (samples, n)), axis=1)
    count = np.arange(1, n + 1)
    force = K * (count * (l_max - h - L_O) + np.cumsum(h, axis=1))
    peak = force.max(axis=1) / (K * n * L_O)  # K_o = n k when n = n_t l_a / 4a
    return peak.mean(), peak.std()


def grid_stack(curve):
    """Grid rows of a curve CSV as (d, forces[seed, d])."""
    grid = curve["kind"] == "grid"
    seeds = np.unique(curve["seed"][grid])
    d = curve["d"][grid & (curve["seed"] == seeds[0])]
    forces = np.array([curve["force"][grid & (curve["seed"] == s)] for s in seeds])
    return d, forces


def elastic_fit(curve, summary):
    """Per seed (frozen): l_E where F first crosses zero, the slope K from there to the first
    break, and the local slope at contact. Returns arrays over seeds."""
    out = {"l_E": [], "K": [], "K_contact": []}
    for seed, d_break in zip(summary["seed"], summary["d_first_break"]):
        rows = (curve["seed"] == seed) & (curve["kind"] == "grid")
        d, f = curve["d"][rows], curve["force"][rows]
        i = np.argmax(f < 0)
        d_zero = d[i - 1] + f[i - 1] * (d[i] - d[i - 1]) / (f[i - 1] - f[i])
        out["l_E"].append(d_zero - 2 * A)
        span = (d >= d_zero) & (d < d_break)
        slope = np.polyfit(d[span], f[span], 1)[0]
        out["K"].append(-slope * L_O)  # dF/dd in k l_o per 2a -> stiffness in k
        out["K_contact"].append(-(f[1] - f[0]) / (d[1] - d[0]) * L_O)
    return {k: np.array(v) for k, v in out.items()}


def ms(x):
    return f"{np.mean(x):.4g} ± {np.std(x, ddof=1):.2g}" if len(x) > 1 else f"{x[0]:.4g}"


def figure_fig3(cmd):
    frozen, relaxed = read("fig3_frozen.csv"), read("fig3_relaxed.csv")
    rotations, break_only = read("fig3_rotations.csv"), read("fig3_relaxed_break_only.csv")
    fig, ax = plt.subplots(figsize=(7.5, 5))
    d, f = grid_stack(frozen)
    ax.fill_between(d, f.mean(0) - f.std(0), f.mean(0) + f.std(0), color="C0", alpha=0.25, lw=0)
    ax.plot(d, f.mean(0), color="C0", label=f"oedo, rotations frozen (mean ± sd, {len(f)} seeds)")
    one = (frozen["seed"] == 1)
    ax.plot(frozen["d"][one], frozen["force"][one], color="0.4", lw=0.6, label="oedo, frozen, seed 1 (exact peaks)")
    for data, style, label in [(relaxed, "C3", "rotations + lateral relaxed"),
                               (rotations, ":", "rotations relaxed, on axis"),
                               (break_only, "C2", "relaxed, passes without creation")]:
        dd, ff = grid_stack(data)
        kw = {"color": "k", "ls": ":"} if style == ":" else {"color": style}
        ax.plot(dd, ff.mean(0), lw=1.2, label=f"oedo, {label}", **kw)
    x = np.linspace(1, 3.1, 800)
    ax.plot(x, paper_law(x), "k", lw=2, label=r"paper: $K_o(l_E - \mathrm{gap})$ up to U, $K_o = 50k$, $l_E = 0.25$")
    ax.plot(x, continuum_law(x), "k--", lw=1, label="same idealization through the breaking (this study)")
    ax.axhline(0, color="0.7", lw=0.5)
    ax.plot([1.25], [0], "ko")
    ax.annotate("E", (1.25, 0), (1.28, 8))
    ax.plot([2.5], [paper_law(np.array([2.5]))[0]], "ko")
    ax.annotate("U", (2.5, -125), (2.43, -138))
    ax.set_xlabel(r"centre distance $d/2a$")
    ax.set_ylabel(r"axial force on sphere 1, $F/k l_o = F/\pi a^2 P_o$ (repulsive > 0)")
    ax.secondary_yaxis("right", functions=(lambda y: y / 25, lambda y: y * 25)).set_ylabel(r"$F/K_o l_o$")
    ax.set_title(r"Two spheres in traction, $n_t=200$, $l_a=l_o=2a/2$, $E_d/E_o=9$ ($l_{max}=2\cdot 2a$)")
    ax.legend(fontsize=7, loc="lower left")
    ax.set_xlim(0.95, 3.1)
    fig.tight_layout()
    fig.savefig(HERE / "fig3_force_separation.png", dpi=130)
    plt.close(fig)

    # Elastic constants and rupture (frozen), and the relaxed variants' peaks.
    s_fr = read("fig3_frozen_summary.csv")
    fit = elastic_fit(frozen, s_fr)
    rows = []
    c, t = cmd["fig3_frozen_summary"]
    n = s_fr["bonds_contact"]
    rows += [
        ("bonds at contact", "50 (formula; text: 10)", ms(n), c, t),
        ("F at contact [k l_o]", "K_o l_E = 25", ms(s_fr["force_contact"]), c, t),
        ("l_E: gap where F = 0 [2a]", "l_o - l_a/2 = 0.25", ms(fit["l_E"]), c, t),
        ("stiffness, l_E to first break [k]", "K_o = 50", ms(fit["K"]), c, t),
        ("stiffness at contact [k]", "K_o = 50", ms(fit["K_contact"]), c, t),
        ("mean bond length at contact [2a]", "l_a/2 = 0.25", ms(s_fr["mean_length_contact"]), c, t),
        ("bond energy as built, at contact [E_o]", "-", ms(frozen["energy"][(frozen["kind"] == "grid") &
                                                                           (frozen["d"] == 1.0)]), c, t),
        ("first break, centre distance [2a]", "l_U = 2.5", ms(s_fr["d_first_break"]), c, t),
        ("F_max [k l_o]", "125", ms(s_fr["force_max"]), c, t),
        ("energy dissipated to separate [E_o]", "n E_d = 450 (text: 10 E_d)", ms(s_fr["dissipated"]), c, t),
    ]
    for name, label in [("fig3_relaxed_summary", "relaxed"), ("fig3_rotations_summary", "rotations relaxed, on axis"),
                        ("fig3_relaxed_break_only_summary", "relaxed, no creation")]:
        s = read(name + ".csv")
        c, t = cmd[name]
        rows += [(f"F_max, {label} [k l_o]", "125", ms(s["force_max"]), c, t),
                 (f"F at contact, {label} [k l_o]", "25", ms(s["force_contact"]), c, t),
                 (f"bonds created, {label}", "-", ms(s["created"]), c, t)]
    check = read("newton_check.csv")
    rows.append(("Newton (force control) vs relaxation: largest abs(d - d_Newton) [2a]", "0",
                 f"{np.max(np.abs(check['newton_d'] - check['d'])):.1e} ({len(check['d'])} points)",
                 cmd["fig3_relaxed_summary"][0], cmd["fig3_relaxed_summary"][1]))
    rows.append(("same, largest abs(E - E_Newton) [E_o]", "0", f"{np.max(np.abs(check['newton_energy'] - check['energy'])):.1e}",
                 cmd["fig3_relaxed_summary"][0], cmd["fig3_relaxed_summary"][1]))
    b = read("bonds_nt200_la0.5.csv")
    c, t = cmd["bonds_nt200_la0.5"]
    rows += [
        ("released, rotations frozen (Newton): centre distance [2a]", "2a + l_E = 1.25", ms(b["released_d_frozen"]), c, t),
        ("released, rotations frozen: lateral slide [2a]", "0", ms(b["released_lateral_frozen"]), c, t),
        ("released, all free (Newton): centre distance [2a]", "1.25", ms(b["released_d"]), c, t),
        ("released, rotations frozen: energy, bonds + core [E_o]", "-", ms(b["released_energy_frozen"]), c, t),
        ("released, both Newton minimizations certified", "-", f"{int(b['released_certified'].sum())} of {len(b['seed'])}", c, t),
        ("released, all free: energy, bonds + core [E_o]", "-", ms(b["released_energy"]), c, t),
    ]
    return rows


def figure_bonds(cmd):
    fig, ax = plt.subplots(figsize=(5.5, 4.5))
    rows = []
    for n_t, marker in [(100, "o"), (200, "s"), (400, "^")]:
        for l_a, color in [(0.25, "C0"), (0.5, "C3")]:
            name = f"bonds_nt{n_t}_la{l_a}"
            s = read(name + ".csv")
            est = n_t * l_a / (4 * A)
            n = s["bonds_contact"]
            ax.errorbar(est, n.mean(), n.std(ddof=1), marker=marker, color=color, capsize=3, ls="none",
                        label=f"n_t={n_t}, l_a/2a={l_a}")
            c, t = cmd[name]
            rows.append((f"bonds at contact, n_t={n_t}, l_a/2a={l_a} (theta_min={s['theta_min'][0]:.3g})",
                         f"{est:g}", f"{ms(n)} (ratio {n.mean() / est:.3f})", c, t))
    x = np.array([0, 110])
    ax.plot(x, x, "k", lw=1, label=r"paper: $n_t l_a / 4a$")
    ax.plot([50], [10], "kx", ms=9, label='paper text, n_t=200: "ten"')
    ax.set_xlabel(r"$n_t l_a / 4a$")
    ax.set_ylabel("bonds between two spheres at contact (oedo, 50 seeds)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(HERE / "bonds_vs_estimate.png", dpi=130)
    plt.close(fig)
    return rows


def figure_fmax(cmd):
    x = np.array([float(f) for f in FRAGILITIES])
    stats = {}
    for v in ["frozen", "relaxed"]:
        runs = [read(f"fmax_{v}_Ed{f}.csv") for f in FRAGILITIES]
        stats[v] = [r["force_max"] for r in runs]
    unit = k_o(200, 0.5) * L_O / (K * L_O)  # K_o l_o in k l_o: 25
    disc = np.array([fmax_discrete(v) for v in x])

    fig, (ax, rx, bx) = plt.subplots(1, 3, figsize=(15, 4.6))
    xs = np.logspace(-2, 3, 400)
    ax.plot(xs[xs > 1], fmax_paper(xs[xs > 1]), "k", label=r"paper: $\sqrt{E_d/E_o} - l_a/2l_o$")
    ax.plot(xs[xs <= 1], fmax_paper(xs[xs <= 1]), "k--", label=r"paper, fragile: $(E_d/E_o)\, l_o/2l_a$")
    usual = np.sqrt(xs) - 0.5
    ax.plot(xs[(xs < 1) & (usual > 0)], usual[(xs < 1) & (usual > 0)], "k:", lw=0.8,
            label="usual formula outside its range")
    for v, color, shift in [("frozen", "C0", 0.95), ("relaxed", "C3", 1.05)]:
        m = np.array([s.mean() for s in stats[v]]) / unit
        e = np.array([s.std(ddof=1) for s in stats[v]]) / unit
        ax.errorbar(x * shift, m, e, marker="o", color=color, ls="none", capsize=3, label=f"oedo, {v}")
    ax.errorbar(x, disc[:, 0], disc[:, 1], marker="s", mfc="none", color="0.4", ls="none", capsize=2,
                label="paper's idealization, 50 discrete bonds")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$E_d/E_o$")
    ax.set_ylabel(r"$F_{max} / K_o l_o$")
    ax.legend(fontsize=7)
    ax.set_title(r"$n_t = 200$, $l_a = l_o$; $K_o = k n_t l_a/4a$")

    # The same as a ratio to the paper's formula (its own case on either side of E_d = E_o).
    for v, color, shift in [("frozen", "C0", 0.95), ("relaxed", "C3", 1.05)]:
        r = [s / unit / fmax_paper(xi) for s, xi in zip(stats[v], x)]
        rx.errorbar(x * shift, [q.mean() for q in r], [q.std(ddof=1) for q in r], marker="o", color=color,
                    ls="none", capsize=3, label=f"oedo, {v}")
    rx.errorbar(x, disc[:, 0] / fmax_paper(x), disc[:, 1] / fmax_paper(x), marker="s", mfc="none", color="0.4",
                ls="none", capsize=2, label="idealization, 50 discrete bonds")
    rx.axhline(1, color="k", lw=1)
    rx.set_xscale("log")
    rx.set_xlabel(r"$E_d/E_o$")
    rx.set_ylabel("measured / paper's formula")
    rx.legend(fontsize=7)

    # Eq. (5): P_dis*/P_o = (n_t l_a / 4a) F_max/(K_o l_o), against F_max / (pi a^2 P_o) measured.
    for n_t, color in [(200, "C0"), (400, "C2")]:
        eq5 = n_t * 0.5 / (4 * A) * fmax_paper(xs)
        bx.plot(xs[xs > 1], eq5[xs > 1], color=color, label=f"Eq. (5), n_t={n_t}")
        bx.plot(xs[xs <= 1], eq5[xs <= 1], "--", color=color, label=f"fragile analogue, n_t={n_t}")
    for v, marker in [("frozen", "o"), ("relaxed", "D")]:
        m = np.array([s.mean() for s in stats[v]])
        bx.plot(x, m, marker, color="C0", mfc="none" if v == "relaxed" else "C0", label=f"oedo {v}, n_t=200")
        f400 = read(f"fmax_{v}_Ed1_nt400.csv")["force_max"]
        bx.plot([1], [f400.mean()], marker, color="C2", mfc="none" if v == "relaxed" else "C2",
                label=f"oedo {v}, n_t=400")
    bx.plot([1, 1], [25, 50], "k*", ms=9, label="paper Fig. 5 caption: 25, 50")
    bx.plot([0.04], [1.25], "kx", ms=8, label="paper Fig. 8: sediment jumps at P/P_o = 1.25")
    bx.set_xscale("log")
    bx.set_yscale("log")
    bx.set_xlabel(r"$E_d/E_o$")
    bx.set_ylabel(r"$P^*_{dis}/P_o$  vs  $F_{max}/\pi a^2 P_o$")
    bx.legend(fontsize=6.5)
    fig.tight_layout()
    fig.savefig(HERE / "fmax_vs_fragility.png", dpi=130)
    plt.close(fig)

    rows = []
    for i, f in enumerate(FRAGILITIES):
        paper = float(fmax_paper(x[i]))
        regime = "fragile" if x[i] < 1 else "usual"
        for v in ["frozen", "relaxed"]:
            c, t = cmd[f"fmax_{v}_Ed{f}"]
            run = read(f"fmax_{v}_Ed{f}.csv")
            per_bond = run["force_max"] / (run["bonds_contact"] + run["created"])  # K_o -> k n, n measured
            rows.append((f"F_max/K_o l_o, E_d/E_o={f}, {v}", f"{paper:.4g} ({regime})",
                         f"{ms(run['force_max'] / unit)}; with K_o = k n (n measured): {ms(per_bond)}; "
                         f"50 discrete bonds: {disc[i, 0]:.4g} ± {disc[i, 1]:.2g}", c, t))
        c, t = cmd[f"fmax_frozen_Ed{f}"]
        rows.append((f"P_dis*/P_o Eq. (5), E_d/E_o={f} vs F_max/pi a^2 P_o (frozen)",
                     f"{50 * (math.sqrt(x[i]) - 0.5):.4g}" + (f" (fragile analogue {50 * paper:.3g})" if x[i] < 1 else ""),
                     ms(stats["frozen"][i]), c, t))
    for v in ["frozen", "relaxed"]:
        c, t = cmd[f"fmax_{v}_Ed1_nt400"]
        rows.append((f"P_dis*/P_o, n_t=400, E_d/E_o=1, {v}", "50 (Eq. 5 and Fig. 5)",
                     ms(read(f"fmax_{v}_Ed1_nt400.csv")["force_max"]), c, t))
    return rows


def figure_shapes():
    """Frozen curves of every fragility on one scale: gap / l_max against F / F_max of the paper, so
    that the idealization peaks at -1 and ruptures at 1 in both the usual and the fragile case."""
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for i, f in enumerate(FRAGILITIES):
        x = float(f)
        d, force = grid_stack(read(f"fmax_frozen_Ed{f}_curve.csv"))
        l_max = L_O * (1 + math.sqrt(x))
        f_max = float(fmax_paper(x)) * k_o(200, 0.5) * L_O / (K * L_O)
        ax.plot((d - 1) / l_max, force.mean(0) / f_max, color=f"C{i}", label=f"E_d/E_o={f}")
        ax.plot((d - 1) / l_max, continuum_law(d, l_max=l_max) / f_max, "--", color=f"C{i}", lw=0.8)
    ax.axhline(0, color="0.7", lw=0.5)
    ax.set_ylim(-1.6, 1.6)
    ax.set_xlabel(r"gap$/l_{max}$")
    ax.set_ylabel(r"$F/F_{max}$ (paper's $F_{max}$ of each $E_d/E_o$)")
    ax.set_title("oedo, rotations frozen, mean of 20 seeds; dashed: the idealization", fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(HERE / "force_separation_fragility.png", dpi=130)
    plt.close(fig)


def main():
    cmd = commands()
    rows = figure_fig3(cmd) + figure_bonds(cmd) + figure_fmax(cmd)
    figure_shapes()
    with open(HERE / "results.md", "w") as f:
        f.write("# Two spheres: results (written by plot.py from out/; units of MODEL.md)\n\n")
        f.write("Forces in k l_o = pi a^2 P_o, lengths in 2a, energies in E_o; mean ± sd over seeds. "
                "Seconds: wall time of the command (all its seeds), one core. Commands run from "
                "studies/two_spheres/ with study_two_spheres from $BUILD/studies/.\n\n")
        f.write("| quantity | paper | oedo | command | s |\n|---|---|---|---|---|\n")
        for q, p, o, c, t in rows:
            f.write(f"| {q} | {p} | {o} | `{c}` | {t:.1f} |\n")


if __name__ == "__main__":
    main()
