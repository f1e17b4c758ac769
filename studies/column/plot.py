#!/usr/bin/python3
"""Column study figures (PNG, matplotlib Agg). Reads out/*.h5 through analyse.py; run after run.sh.

  fig_measures.png   H, twist, tilt and bend versus the load, for every solver, intact and defective
  fig_control.png    the paper-rule stepper at one constant pressure against its pressure ramp
  fig_states.png     sphere renderings (side and top views) of the states: twisted, buckled, folded
  fig_pair.png       two spheres bonded at contact: the paper's bundle reading against the minima
"""
import glob
import os

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import analyse  # noqa: E402

HERE, OUT = analyse.HERE, analyse.OUT
A = analyse.A_RADIUS
CORNER_COLOURS = np.array([[0.85, 0.25, 0.20], [0.20, 0.45, 0.85], [0.95, 0.75, 0.15]])

STYLE = {  # run name -> label, colour, line style
    "newton": ("Newton", "C0", "-"),
    "newton_missing": ("Newton, sphere missing", "C0", "--"),
    "explicit_paper": ("explicit, paper's rule", "C3", "-"),
    "explicit_paper_missing": ("explicit, paper's rule, sphere missing", "C3", "--"),
    "explicit_paper_slab": ("explicit, paper's rule, slab loading", "m", "-."),
    "explicit_tight": ("explicit, stop 1e-5", "C2", "-"),
    "explicit_paper_box3.5": ("explicit, paper's rule, box 3.5", "C1", ":"),
    "newton_box3.5": ("Newton, box 3.5", "C9", ":"),
}


def path(name):
    return os.path.join(OUT, name + ".h5")


# ---------------------------------------------------------------- renderer
def render(x, corner, wall=None, view="side", azim=30.0, px=90):
    """Orthographic ray-cast of spheres of radius a: shaded image (h, w, 3) and its extent.

    view 'side' looks horizontally along azimuth azim (deg); 'top' looks down -z."""
    if view == "side":
        az = np.radians(azim)
        d = np.array([np.cos(az), np.sin(az), 0.0])  # viewing direction (into the screen)
        up = np.array([0.0, 0.0, 1.0])
    else:
        d = np.array([0.0, 0.0, -1.0])
        up = np.array([0.0, 1.0, 0.0])
    right = np.cross(d, up)
    s, t, depth = x @ right, x @ up, x @ d
    pad = 0.3
    s0, s1, t0, t1 = s.min() - A - pad, s.max() + A + pad, t.min() - A - pad, t.max() + A + pad
    if wall is not None and view == "side":
        t0, t1 = min(t0, wall[0] - 0.2), max(t1, wall[1] + 0.2)
    w, h = int((s1 - s0) * px), int((t1 - t0) * px)
    S, T = np.meshgrid(np.linspace(s0, s1, w), np.linspace(t1, t0, h))
    zbuf = np.full((h, w), np.inf)
    img = np.ones((h, w, 3))
    light = -d * 0.6 + up * 0.6 + right * (-0.5)
    light /= np.linalg.norm(light)
    order = np.argsort(depth)[::-1]
    for i in order:
        rho2 = (S - s[i]) ** 2 + (T - t[i]) ** 2
        inside = rho2 < A * A
        if not inside.any():
            continue
        dz = np.sqrt(np.maximum(A * A - rho2, 0))
        zhit = depth[i] - dz
        m = inside & (zhit < zbuf)
        zbuf[m] = zhit[m]
        nrm = ((S[m] - s[i])[:, None] * right + (T[m] - t[i])[:, None] * up - dz[m][:, None] * d) / A
        lam = np.clip(nrm @ light, 0, 1)
        spec = np.clip(nrm @ (light - d) / np.linalg.norm(light - d), 0, 1) ** 30
        c = CORNER_COLOURS[corner[i]]
        img[m] = np.clip(c * (0.25 + 0.75 * lam[:, None]) + 0.35 * spec[:, None], 0, 1)
    if wall is not None and view == "side":
        for zw in wall:
            row = int(round((t1 - zw) / (t1 - t0) * (h - 1)))
            img[max(row - 2, 0):row + 2, :] = 0.35
    return img, (s0, s1, t0, t1)


def snapshot(name, k):
    with h5py.File(path(name), "r") as f:
        if k < 0:
            k = len(f["/snapshots"]) + k
        g = f[f"/snapshots/{k}"]
        x = g["position"][:]
        layers = int(analyse.scene_value(f, "initial.column_layers", 8))
        missing = int(analyse.scene_value(f, "initial.column_missing", -1))
        lmap = analyse.layer_map(len(x), layers, missing)
        corner = np.zeros(len(x), int)
        for row in lmap:
            for c, i in row:
                corner[i] = c
        box = g.attrs["box"]
        return (x, corner, (g.attrs["wall_bottom"], g.attrs["wall_top"]), float(g.attrs["pressure"]),
                float(box[0] * box[1]), k)


def pick(rows, pred, fallback=-1):
    for r in rows:
        if pred(r):
            return r["snapshot"]
    return rows[fallback]["snapshot"]


def fig_states(runs):
    """Two rows: the paper's explicit rule, then Newton; columns: start, twisted, buckled/fallen, folded."""
    ex, exm, nw, nwm = (runs.get(n) for n in ("explicit_paper", "explicit_paper_missing", "newton",
                                              "newton_missing"))
    panels = []
    if ex:
        # twisted: the last state before the largest drop of H; buckled: the last state
        drops = [(ex[i - 1]["H"] - ex[i]["H"], i) for i in range(2, len(ex))]
        ib = max(drops)[1]
        panels.append([("explicit_paper", 0, "initial prism"),
                       ("explicit_paper", pick(ex, lambda r: r["P_eq"] >= 0.99 and r["snapshot"] < ib, ib - 1),
                        "twisted"),
                       ("explicit_paper", ex[-1]["snapshot"], "buckled"),
                       ("explicit_paper_missing", exm[-1]["snapshot"], "folded (sphere missing)")])
    if nw:
        drops = [(nw[i - 1]["H"] - nw[i]["H"], i) for i in range(2, len(nw))]
        ib = max(drops[:len(drops) // 2] or drops)[1]
        panels.append([("newton", 1, "first pressure"),
                       ("newton", ib, "after the fall"),
                       ("newton", pick(nw, lambda r: r["P_eq"] >= 0.99), "loaded"),
                       ("newton_missing", 1, "first pressure")])
    rowsfig = len(panels)
    fig, axes = plt.subplots(2 * rowsfig, 4, figsize=(13, 7.0 * rowsfig),
                             gridspec_kw=dict(height_ratios=[2.4, 1] * rowsfig))
    for r, row in enumerate(panels):
        side, top = [], []
        for c, (name, k, label) in enumerate(row):
            x, corner, wall, P, area, k = snapshot(name, k)
            Peq = P * area / (3 * np.pi * A * A)
            m = next(rr for rr in runs[name] if rr["snapshot"] == k)
            # look across the lean (or the bend) so that it shows in the side view
            cen = m["centroids"]
            v = cen[-1, :2] - cen[0, :2]
            if np.linalg.norm(v) < 0.3:
                rel = cen - cen[0]
                u = (cen[-1] - cen[0]) / np.linalg.norm(cen[-1] - cen[0])
                off = rel - np.outer(rel @ u, u)
                v = off[int(np.argmax(np.linalg.norm(off, axis=1))), :2]
            azim = np.degrees(np.arctan2(v[1], v[0])) + 90 if np.linalg.norm(v) > 1e-6 else 30.0
            ax = axes[2 * r, c]
            img, ext = render(x, corner, wall, "side", azim=azim)
            ax.imshow(img, extent=ext, interpolation="bilinear")
            side.append((ax, ext))
            miss = " (sphere 7 missing)" if m["missing"] >= 0 else ""
            ax.set_title(f"{STYLE[name][0].replace(', sphere missing', '')}{miss}\n{label}: P_eq = {Peq:.2g} P_o\n"
                         f"H = {m['H']:.2f}, twist {m['twist']:.0f}/{m['twist_max']:.0f} deg, "
                         f"tilt {m['tilt']:.2f}, bend {m['bend']:.2f}", fontsize=8.5)
            ax.set_xticks([])
            ax.set_ylabel("z [2a]" if c == 0 else "")
            ax2 = axes[2 * r + 1, c]
            img, ext = render(x, corner, None, "top")
            ax2.imshow(img, extent=ext, interpolation="bilinear")
            top.append((ax2, ext))
            ax2.set_xticks([])
            ax2.set_yticks([])
            ax2.set_title("top view", fontsize=8)
        # one scale per row: the widest and tallest panel sets the frame of all
        for group in (side, top):
            W = max(e[1] - e[0] for _, e in group)
            Hh = max(e[3] - e[2] for _, e in group)
            z0 = min(e[2] for _, e in group)
            for ax, e in group:
                cx = (e[0] + e[1]) / 2
                ax.set_xlim(cx - W / 2, cx + W / 2)
                if group is side:
                    ax.set_ylim(z0, z0 + Hh)
                else:
                    cy = (e[2] + e[3]) / 2
                    ax.set_ylim(cy - Hh / 2, cy + Hh / 2)
    fig.suptitle("Triangular column of permanent bonds, 6 layers. Sphere colour = corner 0/1/2 of its layer; "
                 "grey lines: pistons;\nside views look across the lean or bend; twist = mean/max |layer twist|",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(HERE, "fig_states.png"), dpi=100)
    plt.close(fig)


def fig_measures(runs):
    fig, axes = plt.subplots(2, 2, figsize=(11, 8), sharex=True)
    for name, rows in runs.items():
        if name not in STYLE:
            continue
        lab, col, ls = STYLE[name]
        rr = rows[1:]
        Peq = [r["P_eq"] for r in rr]
        for ax, key in zip(axes.flat, ("H", "twist", "tilt", "bend")):
            ax.plot(Peq, [r[key] for r in rr], ls, color=col, marker=".", ms=4, label=lab)
            img = [r["P_eq"] for r in rr if r["image"] > 0]
            if key == "H" and img:
                ax.plot(img, [r["H"] for r in rr if r["image"] > 0], "x", color=col, ms=5)
    singles = [rows[1] for n, rows in runs.items() if n.startswith("single_")]
    if singles:
        for ax, key in zip(axes.flat, ("H", "twist", "tilt", "bend")):
            ax.plot([r["P_eq"] for r in singles], [r[key] for r in singles], "*", color="navy", ms=10,
                    label="Newton from scratch, one load each")
    axes[0, 0].axhline(6.0, color="k", lw=0.6)
    axes[0, 0].set_ylabel("H [2a]  (x: touches its periodic image)")
    axes[0, 1].set_ylabel("mean |layer twist| [deg]")
    axes[1, 0].set_ylabel("tilt: top-bottom lateral offset [2a]")
    axes[1, 1].set_ylabel("bend: centroid off the top-bottom line [2a]")
    for ax in axes.flat:
        ax.set_xscale("log")
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("P_eq = P A / (3 pi a^2)  [P_o]  (load per end sphere)")
    axes[0, 1].legend(fontsize=7.5)
    fig.suptitle("6-layer triangular column between pistons, permanent bonds (box 10 x 10 unless noted)")
    fig.tight_layout()
    fig.savefig(os.path.join(HERE, "fig_measures.png"), dpi=110)
    plt.close(fig)


def fig_control(runs):
    ramp, const = runs.get("explicit_paper"), runs.get("explicit_constant")
    if not (ramp and const):
        return
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    for rows, lab, col in ((ramp, "pressure ramp (x 10^0.25 per step)", "C3"),
                           (const, f"constant P_eq = {const[1]['P_eq']:.2g}", "k")):
        rr = rows[1:]
        n = np.arange(1, len(rr) + 1)
        axes[0].plot(n, [r["twist"] for r in rr], ".-", color=col, label=lab)
        axes[1].plot(n, [r["H"] for r in rr], ".-", color=col, label=lab)
        axes[2].plot(n, [r["energy_bonds"] for r in rr], ".-", color=col, label=lab)
    if "newton" in runs:
        axes[2].axhline(runs["newton"][1]["energy_bonds"], color="C0", ls="--", label="Newton, first pressure")
    axes[0].set_ylabel("mean |layer twist| [deg]")
    axes[1].set_ylabel("H [2a]")
    axes[2].set_ylabel("bond energy [E_o]")
    for ax in axes:
        ax.set_xlabel("pressure step (>= 20 moves each)")
        ax.grid(alpha=0.3)
    axes[2].legend(fontsize=8)
    fig.suptitle("Paper's stop rule: the twist grows with the number of pressure steps, not with the pressure")
    fig.tight_layout()
    fig.savefig(os.path.join(HERE, "fig_control.png"), dpi=110)
    plt.close(fig)


def fig_pair():
    files = [path(f"pair_{s}") for s in ("newton", "explicit_tight", "explicit_paper")]
    if not all(os.path.exists(p) for p in files):
        return
    pr = analyse.pair_analysis(*files)
    gs, Es = pr["axial_scan"]
    ss, Esh, _ = pr["shear_scan"]
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4.6), sharey=True)
    ax.plot(1 + gs, Es, "k-", label="pulled apart along the axis, no rotation\n(the paper's bundle reading)")
    ax.axvline(1 + pr["gap_E"], color="k", ls=":", lw=0.8)
    ax.text(1 + pr["gap_E"], 12, " l_E = l_o - l_a/2", fontsize=8)
    bx.plot(ss, Esh, "k-", label="from the paper's state: sphere 1 slides sideways,\nno rotation, gap re-optimised, "
            "no overlap")
    marks = (("newton", "Newton", "C0", "o", 11), ("explicit_tight", "explicit, stop 1e-7", "C2", "s", 6),
             ("explicit_paper", "explicit, paper's rule", "C3", "^", 8))
    for name, lab, col, mk, ms in marks:
        d = pr[name]
        kw = dict(color=col, ms=ms, mfc="none" if name == "newton" else col, mew=2, ls="none")
        ax.plot([d["centre_distance"]], [d["E"]], mk, label=f"{lab}: E = {d['E']:.2f} E_o, {d['steps']} steps", **kw)
        bx.plot([d["lateral"]], [d["E"]], mk, label=f"{lab} (lateral offset {d['lateral']:.2f})", **kw)
    ax.set_yscale("log")
    ax.set_xlabel("centre distance [2a]")
    bx.set_xlabel("lateral offset of sphere 1, in sphere 0's frame [2a]")
    ax.set_ylabel("bond energy of the bundle [E_o]")
    ax.set_title(f"Two spheres, {pr['bonds']} bonds created at contact (l_a = l_o = 0.5): axial", fontsize=10)
    bx.set_title(f"... and sideways: transverse stiffness sum k(1 - l_o/l) = {pr['K_transverse']:.1f} k < 0",
                 fontsize=10)
    ax.legend(fontsize=7.5, loc="lower right")
    bx.legend(fontsize=7.5, loc="lower left")
    for a_ in (ax, bx):
        a_.grid(alpha=0.3, which="both")
    fig.tight_layout()
    fig.savefig(os.path.join(HERE, "fig_pair.png"), dpi=110)
    plt.close(fig)


def main():
    runs = {}
    for name in list(STYLE) + ["explicit_constant"]:
        if os.path.exists(path(name)):
            runs[name] = analyse.read_column(path(name))
    for p in sorted(glob.glob(os.path.join(OUT, "single_*.h5"))):
        runs[os.path.basename(p)[:-3]] = analyse.read_column(p)
    fig_measures(runs)
    fig_control(runs)
    fig_states(runs)
    fig_pair()
    print("figures written in", HERE)


if __name__ == "__main__":
    main()
