#!/usr/bin/env python3
"""Density profiles phi(z) between the pistons and x-z projections (the paper's Fig. 6), and the
boundary layer at the pistons.

Why: the paper says its sediments stay homogeneous (Fig. 6); README.md explained the lower phi of
N = 256 at E_d/E_o = 1 (0.677 against 0.702 for N = 512 at P/P_o = 10^4) by a layer of low density
at the pistons that weighs twice as much in a column half as high. This measures it.

phi(z): the exact volume of every sphere inside each bin (spherical caps, volume.slab_volumes),
divided by the bin volume Lx Ly dz, bins of H / round(H / 0.5) (about half a diameter) filling
[wall_bottom, wall_top] exactly; thin lines show the dz -> 0 limit (the area fraction cut by a
plane). Bulk phi: the same in the middle half of the column. Per wall, the deficit
Delta = (phi_bulk - phi) H / 2 (solid missing per unit wall area, in diameters) and the
displacement thickness Delta / phi_bulk. The boundary-layer prediction for N = 256 uses the N = 512
bulk and Delta at the same pressure: phi = phi_b s / (s + 2 Delta), s = N v / (Lx Ly).
Nominal sphere volumes throughout (overlaps counted twice; phi_star.py has the corrected phi).

Writes fig6_profiles.png and fig6_projections.png, prints the tables (structure.py puts them into
structure.md). Run: /usr/bin/python3 studies/compaction/profiles.py [case for the projections]
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.collections import EllipseCollection

from volume import A_RADIUS, HERE, V_SPHERE, complete_cases, cross_section, read_snapshots, slab_volumes, \
    snapshot_pressures

PROFILE_CASES = ["fig8_Ed9_s1", "fig8_Ed9_s2", "fig5_Ed1_N512_nt200", "fig5_Ed1_N256_nt200"]
PROJECTION_CASE = "fig8_Ed4_s1"  # the paper's Fig. 6: E_d/E_o = 4, N = 500
TARGETS = [None, 1.0, 10.0, 100.0, "last"]  # None: the first step (P/P_o = 0.01)
BIN = 0.5
ZOOM = 9.3  # height [2a] of the zoomed panels of fig6_projections.png (the column at the first step fits)


def target_indices(name):
    """Snapshot indices of the first step, P/P_o nearest 1, 10, 100, and the last one."""
    p = snapshot_pressures(name)
    out = []
    for t in TARGETS:
        if t is None:
            out.append(1)
        elif t == "last":
            out.append(len(p) - 1)
        else:
            out.append(int(np.argmin(np.abs(np.log(np.maximum(p, 1e-30)) - np.log(t)))))
    return out


def profile(s, bin_width=BIN):
    """Bin edges, binned phi, fine grid and area fraction, bulk phi (middle half) of one snapshot."""
    z = s["position"][:, 2]
    wb, wt = s["wall_bottom"], s["wall_top"]
    area = s["box"][0] * s["box"][1]
    h = wt - wb
    nb = max(1, int(round(h / bin_width)))
    edges = np.linspace(wb, wt, nb + 1)
    phi_bins = slab_volumes(z, edges) / (area * np.diff(edges))
    grid = np.linspace(wb, wt, max(50, int(h / 0.01)))
    phi_fine = cross_section(z, grid) / area
    lo, hi = wb + h / 4, wt - h / 4
    bulk = slab_volumes(z, np.array([lo, hi]))[0] / (area * (hi - lo))
    nominal = len(z) * V_SPHERE / (area * h)
    return dict(edges=edges, phi_bins=phi_bins, grid=grid, phi_fine=phi_fine, bulk=bulk, nominal=nominal,
                H=h, area=area, N=len(z), pressure=s["pressure"], wb=wb, wt=wt)


def layer_row(pr):
    delta = (pr["bulk"] - pr["nominal"]) * pr["H"] / 2
    wall_bin = 0.5 * (pr["phi_bins"][0] + pr["phi_bins"][-1])
    return dict(delta=delta, thickness=delta / pr["bulk"] if pr["bulk"] > 0 else np.nan, wall_bin=wall_bin)


def boundary_table(cases):
    """Markdown: per case and pressure, H, whole-column and bulk phi, deficit, thickness; prediction."""
    lines = ["| case | P/P_o | H [2a] | phi column (nominal) | phi bulk (middle half) | phi wall bins | "
             "Delta per wall [2a] | Delta / phi_bulk [2a] |", "|---|---|---|---|---|---|---|---|"]
    rows = {}
    for name in cases:
        snaps = read_snapshots(name, target_indices(name))
        for s in snaps:
            pr = profile(s)
            lr = layer_row(pr)
            rows[(name, s["index"])] = (pr, lr)
            lines.append(f"| {name} | {pr['pressure']:.3g} | {pr['H']:.3f} | {pr['nominal']:.4f} | {pr['bulk']:.4f} | "
                         f"{lr['wall_bin']:.3f} | {lr['delta']:.3f} | {lr['thickness']:.3f} |")
    text = "\n".join(lines) + "\n"
    big, small = "fig5_Ed1_N512_nt200", "fig5_Ed1_N256_nt200"
    if big in cases and small in cases:
        text += ("\nBoundary-layer prediction of the N = 256 column from the N = 512 bulk phi and deficit at the same "
                 "pressure, phi = phi_b s / (s + 2 Delta), s = N v / (Lx Ly) (a column with the bulk density of "
                 "N = 512 and its two wall layers):\n\n"
                 "| P/P_o | phi N=512 | phi N=256 measured | predicted | share of the gap explained |\n"
                 "|---|---|---|---|---|\n")
        for kb, ks in zip(target_indices(big), target_indices(small)):
            pb, lb = rows[(big, kb)]
            ps, _ = rows[(small, ks)]
            s_solid = ps["N"] * V_SPHERE / ps["area"]
            pred = pb["bulk"] * s_solid / (s_solid + 2 * lb["delta"])
            gap = pb["nominal"] - ps["nominal"]
            share = (pb["nominal"] - pred) / gap if abs(gap) > 1e-9 else np.nan
            text += (f"| {pb['pressure']:.3g} | {pb['nominal']:.4f} | {ps['nominal']:.4f} | {pred:.4f} | "
                     f"{share:.2f} |\n")
    return text, rows


def fig_profiles(cases, rows):
    fig, axes = plt.subplots(1, len(cases) + 1, figsize=(3.8 * (len(cases) + 1), 4.6))
    colours = plt.cm.viridis(np.linspace(0, 0.9, len(TARGETS)))
    for ax, name in zip(axes, cases):
        for c, k in zip(colours, target_indices(name)):
            pr, _ = rows[(name, k)]
            ax.stairs(pr["phi_bins"], pr["edges"] - pr["wb"], orientation="horizontal", color=c, lw=1.6,
                      label=f"P/P_o = {pr['pressure']:.3g}: phi {pr['nominal']:.3f}, bulk {pr['bulk']:.3f}")
            ax.plot(pr["phi_fine"], pr["grid"] - pr["wb"], color=c, lw=0.5, alpha=0.6)
        ax.set_xlabel("phi(z): bins of ~0.5 (thick), plane cut (thin)")
        ax.set_ylabel("z - z_bottom piston [2a]")
        ax.set_title(name, fontsize=9)
        ax.set_xlim(0, 1.0)
        ax.legend(fontsize=6, loc="upper right")
    ax = axes[-1]
    for name, style in zip(cases, ["-", "-.", "--", ":"]):
        k = target_indices(name)[-1]
        pr, _ = rows[(name, k)]
        d = np.minimum(pr["grid"] - pr["wb"], pr["wt"] - pr["grid"])
        order = np.argsort(d)
        ax.plot(pr["phi_fine"][order], d[order], style, lw=1,
                label=f"{name}, H = {pr['H']:.2f}, bulk {pr['bulk']:.3f}")
    ax.axhline(A_RADIUS, color="grey", lw=0.5)
    ax.set_ylim(0, 2.0)
    ax.set_xlabel("area fraction cut by a plane (both walls)")
    ax.set_ylabel("distance from the nearest piston [2a]")
    ax.set_title(f"last pressure, P/P_o = {pr['pressure']:.3g}", fontsize=9)
    ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(os.path.join(HERE, "fig6_profiles.png"), dpi=130)
    plt.close(fig)


def draw_projection(ax, s, z_top0):
    x = s["position"].copy()
    lx = s["box"][0]
    x[:, 0] %= lx
    x[:, 1] %= s["box"][1]
    pts, depth = [x[:, [0, 2]]], [x[:, 1]]
    for shift in (-lx, lx):  # periodic images of the discs that cross x = 0 or x = Lx
        near = (x[:, 0] + shift > -A_RADIUS) & (x[:, 0] + shift < lx + A_RADIUS)
        pts.append(x[near][:, [0, 2]] + [shift, 0])
        depth.append(x[near, 1])
    pts, depth = np.vstack(pts), np.concatenate(depth)
    col = EllipseCollection(np.ones(len(pts)), np.ones(len(pts)), np.zeros(len(pts)), units="xy", offsets=pts,
                            offset_transform=ax.transData, cmap="coolwarm", alpha=0.55, edgecolors="k",
                            linewidths=0.15)
    col.set_array(depth)
    ax.add_collection(col)
    for zw in (s["wall_bottom"], s["wall_top"]):
        ax.axhline(zw, color="k", ls="--", lw=0.8)
    ax.axhline(z_top0, color="grey", ls=":", lw=0.8)
    ax.set_xlim(0, lx)


def fig_projections(name):
    k_all = [0] + target_indices(name)
    snaps = read_snapshots(name, k_all)
    z_top0 = snaps[0]["wall_top"]
    fig = plt.figure(figsize=(17, 10))
    gs = fig.add_gridspec(2, 2 * len(snaps), width_ratios=[4, 1.3] * len(snaps), height_ratios=[4.5, 1])
    for j, s in enumerate(snaps):
        pr = profile(s)
        # Row 1: the common frame of the paper's Fig. 6 (dashed: pistons now; dotted: initial top piston).
        ax = fig.add_subplot(gs[0, 2 * j])
        draw_projection(ax, s, z_top0)
        ax.set_ylim(-0.5, z_top0 + 0.5)
        label = "initial sediment" if s["index"] == 0 else f"P/P_o = {s['pressure']:.3g}"
        ax.set_title(f"{label}\nphi = {pr['nominal']:.3f}", fontsize=8)
        ax.set_xlabel("x [2a]", fontsize=7)
        if j == 0:
            ax.set_ylabel("z [2a]")
        axp = fig.add_subplot(gs[0, 2 * j + 1], sharey=ax)
        axp.stairs(pr["phi_bins"], pr["edges"], orientation="horizontal", color="k")
        axp.set_xlim(0, 0.9)
        axp.tick_params(labelleft=False, labelsize=6)
        axp.set_xlabel("phi(z)", fontsize=7)
        # Row 2: the column itself, true aspect ratio, with its profile.
        ax2 = fig.add_subplot(gs[1, 2 * j])
        draw_projection(ax2, s, np.nan)
        ax2.set_ylim(pr["wb"] - 0.3, pr["wb"] + ZOOM - 0.3)  # one scale for all, about the true aspect
        ax2.tick_params(labelsize=6)
        ax2p = fig.add_subplot(gs[1, 2 * j + 1], sharey=ax2)
        ax2p.stairs(pr["phi_bins"], pr["edges"], orientation="horizontal", color="k")
        ax2p.plot(pr["phi_fine"], pr["grid"], lw=0.5, color="tab:blue")
        ax2p.set_xlim(0, 1.0)
        ax2p.tick_params(labelleft=False, labelsize=6)
    fig.suptitle(f"Fig. 6 analogue: x-z projections of {name} (discs of diameter 2a, colour = y; "
                 f"row 2: the lowest {ZOOM:g} diameters of each column, one scale, with phi(z) in bins of ~0.5 "
                 f"and the plane cut)", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(HERE, "fig6_projections.png"), dpi=120)
    plt.close(fig)


def main(projection_case=PROJECTION_CASE):
    """The tables as markdown, or None when a profile case has no complete file in out/ (a table
    of some of them would read as the whole)."""
    done = complete_cases()
    if projection_case in done:
        fig_projections(projection_case)
    else:
        print("no projections:", projection_case, "is not complete")
    missing = [c for c in PROFILE_CASES if c not in done]
    if missing:
        print("profiles: no complete file for", ", ".join(missing), "; tables and fig6_profiles.png left as they are")
        return None
    text, rows = boundary_table(PROFILE_CASES)
    fig_profiles(PROFILE_CASES, rows)
    print(text)
    return text


if __name__ == "__main__":
    main(*(sys.argv[1:2]))
