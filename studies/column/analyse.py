#!/usr/bin/python3
"""Column study (paper Fig. 4): shape measures of a triangular column and the two-sphere bundle.

Reads the HDF5 files that run.sh wrote into out/ and writes
  results.csv       one row per run and snapshot (pressure, H, twist, tilt, bend, energies, solver state)
  results.md        the small table of key numbers quoted in README.md
  pair.csv          the two-sphere bundle numbers (paper's reading versus the relaxed minima)

Geometry of the column: layer l holds spheres 3l, 3l+1, 3l+2 (corner c = index - 3l); with
initial.column_missing = K, sphere K is absent and the later indices shift down by one.

Measures (lengths in 2a, angles in degrees):
  H          wall_top - wall_bottom
  layer twist between layers l and l+1: signed rotation, about the local column axis, of layer l+1's
             corners relative to layer l's (2D Procrustes in the plane normal to the axis, over the
             corners both layers hold). The axis is the mean of the two triangle normals. The initial
             column is a prism (all layers aligned), so every layer twist starts at 0; a twist of 60
             deg makes the antiprism in which each sphere nests on two of the layer below.
  twist      mean |layer twist| over the 5 interfaces;  twist_total = sum of layer twists (top vs bottom)
  tilt       horizontal offset of the top layer's centroid from the bottom layer's
  bend       largest distance of a layer centroid from the straight 3D line through the bottom and
             top centroids (0 for a straight column, tilted or not)
  image      number of sphere pairs in contact (centre distance < 1.02) only through a periodic image:
             > 0 means the column leans on its own periodic copy
  P_eq       the load per end sphere, in the paper's slab units: P A / (3 pi a^2). The piston model
             puts the whole P A (A = Lx Ly) on the column's three end spheres; the paper's slab model
             puts pi a^2 P on each (so P_eq = P there). Runs in different boxes compare at equal P_eq.
  H          (slab runs, no walls: max z - min z + 2a)
"""
import csv
import glob
import os
import sys

import h5py
import numpy as np

A_RADIUS = 0.5
L_O = 0.5
K_SPRING = 1.0
E_O = K_SPRING * L_O**2 / 2

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "out")


# ---------------------------------------------------------------- column geometry
def layer_map(n_spheres, layers, missing):
    """For each layer, the list of (corner, row index in the file's arrays)."""
    out = []
    for l in range(layers):
        row = []
        for c in range(3):
            s = 3 * l + c
            if s == missing:
                continue
            row.append((c, s - (1 if 0 <= missing < s else 0)))
        out.append(row)
    assert sum(len(r) for r in out) == n_spheres, "layer map does not match the sphere count"
    return out


def scene_value(f, key, default):
    """A key of the stored scene TOML (flat parse: good enough for numbers)."""
    section, name = key.split(".")
    cur = None
    for line in f.attrs["scene"].splitlines():
        line = line.strip()
        if line.startswith("["):
            cur = line.strip("[]")
        elif cur == section and line.startswith(name + " ") and "=" in line:
            return line.split("=", 1)[1].strip().strip('"')
    return default


def normal(pts):
    if len(pts) < 3:
        return None
    n = np.cross(pts[1] - pts[0], pts[2] - pts[0])
    return n / np.linalg.norm(n)


def column_measures(x, box, lmap):
    """Shape measures of one configuration x (N,3) (positions are not wrapped by oedo)."""
    L = len(lmap)
    cent, corners, normals = [], [], []
    for row in lmap:
        p = {c: x[i] for c, i in row}
        corners.append(p)
        cent.append(np.mean(list(p.values()), axis=0))
        normals.append(normal([p[c] for c in sorted(p)]) if len(p) == 3 else None)
    # a layer with a missing sphere borrows its neighbour's normal, and its centroid is that of the
    # equilateral triangle its two spheres complete (the side the missing corner was on initially)
    for l in range(L):
        if normals[l] is None:
            nb = [normals[m] for m in (l - 1, l + 1) if 0 <= m < L and normals[m] is not None]
            normals[l] = nb[0]
            if len(corners[l]) == 2:
                (c1, p1), (c2, p2) = sorted(corners[l].items())
                e = p2 - p1
                side = np.cross(normals[l], e)
                side /= np.linalg.norm(side)
                cm = 3 - c1 - c2  # the missing corner; in the prism, corner order is counter-clockwise
                sign = 1.0 if (c1, c2, cm) in ((0, 1, 2), (1, 2, 0)) else -1.0
                p3 = (p1 + p2) / 2 + sign * np.sqrt(3) / 2 * np.linalg.norm(e) * side
                cent[l] = (p1 + p2 + p3) / 3
    cent = np.array(cent)
    twists = []
    for l in range(L - 1):
        n1, n2 = normals[l], normals[l + 1]
        if np.dot(n1, n2) < 0:
            n2 = -n2
        ax = n1 + n2
        ax /= np.linalg.norm(ax)
        if np.dot(ax, cent[l + 1] - cent[l]) < 0:
            ax = -ax
        common = sorted(set(corners[l]) & set(corners[l + 1]))
        P1 = np.array([corners[l][c] for c in common])
        P2 = np.array([corners[l + 1][c] for c in common])
        P1 = P1 - P1.mean(0)
        P2 = P2 - P2.mean(0)
        P1 -= np.outer(P1 @ ax, ax)
        P2 -= np.outer(P2 @ ax, ax)
        cr = np.sum(np.cross(P1, P2) @ ax)
        dt = np.sum(P1 * P2)
        twists.append(np.degrees(np.arctan2(cr, dt)))
    twists = np.array(twists)
    d = cent[-1] - cent[0]
    tilt = float(np.hypot(d[0], d[1]))
    u = d / np.linalg.norm(d)
    rel = cent - cent[0]
    bend = float(np.max(np.linalg.norm(rel - np.outer(rel @ u, u), axis=1)))
    # contacts that exist only through a periodic image
    dx = x[:, None, :] - x[None, :, :]
    dm = dx.copy()
    dm[..., :2] -= np.round(dm[..., :2] / box[:2]) * box[:2]
    r, rm = np.linalg.norm(dx, axis=-1), np.linalg.norm(dm, axis=-1)
    iu = np.triu_indices(len(x), 1)
    image = int(np.sum((rm[iu] < 1.02) & (np.abs(r[iu] - rm[iu]) > 1e-9)))
    spacing = np.diff(cent[:, 2])
    return dict(twist=float(np.mean(np.abs(twists))), twist_max=float(np.max(np.abs(twists))),
                twist_total=float(np.sum(twists)), layer_twists=twists, tilt=tilt, bend=bend,
                image=image, spacing_min=float(spacing.min()), centroids=cent)


def read_column(path):
    """Every snapshot of one column run, with its steps row (snapshot k <-> steps row k-1)."""
    rows = []
    with h5py.File(path, "r") as f:
        layers = int(scene_value(f, "initial.column_layers", 8))
        missing = int(scene_value(f, "initial.column_missing", -1))
        solver = scene_value(f, "solver.kind", "?")
        loading = scene_value(f, "loading.model", "piston")
        stop = float(scene_value(f, "solver.explicit_stop_displacement", 0.005))
        ks = sorted(int(s) for s in f["/snapshots"])
        st = f["/steps"]
        cols = [c for c in st]
        for k in ks:
            g = f[f"/snapshots/{k}"]
            x = g["position"][:]
            box = g.attrs["box"]
            lmap = layer_map(len(x), layers, missing)
            m = column_measures(x, box, lmap)
            P = float(g.attrs["pressure"])
            walls = bool(g.attrs.get("has_walls", 1))
            row = dict(run=os.path.basename(path)[:-3], solver=solver, stop=stop, missing=missing,
                       loading=loading, Lx=float(box[0]), Ly=float(box[1]), snapshot=k, P=P,
                       # piston: P A on the column; slab: pi a^2 P on each sphere of an end slab
                       P_eq=P * box[0] * box[1] / (3 * np.pi * A_RADIUS**2) if loading != "slab" else P,
                       H=float(g.attrs["wall_top"] - g.attrs["wall_bottom"]) if walls
                       else float(x[:, 2].max() - x[:, 2].min() + 2 * A_RADIUS))
            row.update({key: m[key] for key in ("twist", "twist_max", "twist_total", "tilt", "bend",
                                                  "image", "spacing_min")})
            row["layer_twists"] = " ".join(f"{t:.1f}" for t in m["layer_twists"])
            row["centroids"] = m["centroids"]  # for the figures; not written to the CSV
            if k == 0 and len(g["bonds"]) and not np.any(g["bond_image"][:]):
                # the initial state has no steps row: its bond energy from the stored pins and bonds
                R = np.array([rotation(q) for q in g["orientation"][:]])
                row["energy_bonds"] = bond_energy(x, R, f["/pins"][:], g["bonds"][:])
            if k >= 1:
                for c in ("energy_bonds", "energy_core", "enthalpy", "iterations", "termination",
                          "certified", "negative_modes", "force_max", "torque_max", "residual_relative",
                          "wall_seconds"):
                    if c in cols:
                        row[c] = float(st[c][k - 1])
            rows.append(row)
    return rows


# ---------------------------------------------------------------- two spheres
def rotation(q):
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def rotvec_matrix(v):
    th = np.linalg.norm(v)
    if th < 1e-300:
        return np.eye(3)
    k = v / th
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(th) * K + (1 - np.cos(th)) * K @ K


def bond_lengths(x, R, pins, bonds):
    i, p, j, q = bonds.T.astype(int)
    pi_ = x[i] + A_RADIUS * np.einsum("nab,nb->na", R[i], pins[i, p])
    pj = x[j] + A_RADIUS * np.einsum("nab,nb->na", R[j], pins[j, q])
    return np.linalg.norm(pj - pi_, axis=1)


def bond_energy(x, R, pins, bonds):
    l = bond_lengths(x, R, pins, bonds)
    return float(np.sum(0.5 * K_SPRING * (l - L_O) ** 2) / E_O)


def pair_analysis(newton, explicit_tight, explicit_paper):
    """Two spheres bonded at contact: the paper's reading of the bundle against the relaxed states."""
    out = {}
    with h5py.File(newton, "r") as f:
        pins = f["/pins"][:]
        bonds = f["/snapshots/1/bonds"][:]
        x0 = f["/snapshots/0/position"][:]
        R0 = np.array([rotation(q) for q in f["/snapshots/0/orientation"][:]])
    axis = (x0[1] - x0[0]) / np.linalg.norm(x0[1] - x0[0])
    out["bonds"] = len(bonds)
    out["E_contact"] = bond_energy(x0, R0, pins, bonds)

    def at_gap(g):
        return x0 + np.outer([0, 1], axis) * g
    # the paper's reading: separate along the line of centres, no rotation; l_E = l_o - l_a/2
    l_E = L_O - 0.5 / 2
    out["gap_E"] = l_E
    out["E_at_lE"] = bond_energy(at_gap(l_E), R0, pins, bonds)
    gs = np.linspace(0, 0.5, 2001)
    Es = [bond_energy(at_gap(g), R0, pins, bonds) for g in gs]
    out["gap_axial_min"] = float(gs[int(np.argmin(Es))])
    out["E_axial_min"] = float(np.min(Es))
    out["axial_scan"] = (gs, np.array(Es))
    # Hessian of the bond energy at the axial minimum: 12 dof (translation, rotation vector) x 2

    def energy_dof(v):
        x = at_gap(out["gap_axial_min"]).copy()
        R = R0.copy()
        for s in range(2):
            x[s] += v[6 * s:6 * s + 3]
            R[s] = rotvec_matrix(v[6 * s + 3:6 * s + 6]) @ R0[s]
        return bond_energy(x, R, pins, bonds)
    h, n = 1e-4, 12
    Hm = np.zeros((n, n))
    I = np.eye(n) * h
    for a in range(n):
        for b in range(a, n):
            Hm[a, b] = Hm[b, a] = (energy_dof(I[a] + I[b]) - energy_dof(I[a] - I[b])
                                   - energy_dof(-I[a] + I[b]) + energy_dof(-I[a] - I[b])) / (4 * h * h)
    w, V = np.linalg.eigh(Hm)
    out["hessian_eigs"] = w
    # forces and torques left at the paper's state (k 2a units): it is not even stationary
    grad = np.array([(energy_dof(I[a]) - energy_dof(-I[a])) / (2 * h) for a in range(n)]) * E_O
    lat = [grad[0:3] - np.dot(grad[0:3], axis) * axis, grad[6:9] - np.dot(grad[6:9], axis) * axis]
    out["lateral_force"] = float(max(np.linalg.norm(v) for v in lat))
    out["torque"] = float(max(np.linalg.norm(grad[3:6]), np.linalg.norm(grad[9:12])) / A_RADIUS)
    # transverse stiffness of the bundle at the paper's gap: sum over bonds of k (1 - l_o / l)
    l_at = bond_lengths(at_gap(out["gap_axial_min"]), R0, pins, bonds)
    out["K_transverse"] = float(np.sum(K_SPRING * (1 - L_O / l_at)))
    out["K_axial"] = float(len(bonds) * K_SPRING)
    out["l_at_lE"] = (float(l_at.min()), float(l_at.max()), int(np.sum(l_at < L_O)))
    # lateral shear from the paper's state along the softest mode's relative displacement,
    # no rotation, the gap re-optimised with the centre distance kept >= 2a (no overlap)
    v = V[:, 0]
    shear = v[6:9] - v[0:3]
    shear -= np.dot(shear, axis) * axis
    u = shear / np.linalg.norm(shear)
    ss = np.linspace(0, 0.7, 71)
    Es_shear, gap_shear = [], []
    for sh in ss:
        gmin = max(np.sqrt(max(1 - sh * sh, 0)) - 1, -0.3)
        gg = np.linspace(gmin, 0.5, 401)
        e = [bond_energy(x0 + np.outer([0, 1], axis * (1 + g) + u * sh) - np.outer([0, 1], axis), R0, pins, bonds)
             for g in gg]
        Es_shear.append(min(e))
        gap_shear.append(gg[int(np.argmin(e))])
    out["shear_scan"] = (ss, np.array(Es_shear), np.array(gap_shear))
    for name, path in (("newton", newton), ("explicit_tight", explicit_tight),
                       ("explicit_paper", explicit_paper)):
        with h5py.File(path, "r") as f:
            g = f["/snapshots/1"]
            x = g["position"][:]
            R = np.array([rotation(q) for q in g["orientation"][:]])
            b = g["bonds"][:]
            st = f["/steps"]
            l = bond_lengths(x, R, pins, b)
            # relative orientation of the two spheres and the line of centres in sphere 0's frame
            Rrel = R[0].T @ R[1]
            ang = np.degrees(np.arccos(np.clip((np.trace(Rrel) - 1) / 2, -1, 1)))
            d_body = R[0].T @ (x[1] - x[0])
            d0 = R0[0].T @ (x0[1] - x0[0])
            off = np.degrees(np.arccos(np.clip(np.dot(d_body, d0) / np.linalg.norm(d_body)
                                               / np.linalg.norm(d0), -1, 1)))
            out[name] = dict(E=bond_energy(x, R, pins, b), E_file=float(st["energy_bonds"][0]),
                             centre_distance=float(np.linalg.norm(x[1] - x[0])),
                             l_min=float(l.min()), l_max=float(l.max()), l_mean=float(l.mean()),
                             relative_rotation=float(ang), contact_shift=float(off),
                             lateral=float(np.linalg.norm(d_body - np.dot(d_body, d0) * d0 / np.dot(d0, d0))),
                             steps=int(st["iterations"][0]), termination=int(st["termination"][0]),
                             force_max=float(st["force_max"][0]), seconds=float(st["wall_seconds"][0]))
    return out


# ---------------------------------------------------------------- tables
def first(rows, cond):
    for r in rows:
        if cond(r):
            return r
    return None


def fmt(v, spec=".3g"):
    return "-" if v is None else format(v, spec)


def main():
    runs = {os.path.basename(p)[:-3]: read_column(p)
            for p in sorted(glob.glob(os.path.join(OUT, "*.h5"))) if not os.path.basename(p).startswith("pair")}
    singles = {n: r for n, r in runs.items() if n.startswith("single_")}
    runs = {n: r for n, r in runs.items() if n not in singles}
    if not runs:
        sys.exit(f"no column runs in {OUT}: run ./run.sh first")
    keys = ["run", "solver", "stop", "missing", "loading", "Lx", "Ly", "snapshot", "P", "P_eq", "H", "twist", "twist_max",
            "twist_total", "tilt", "bend", "image", "spacing_min", "energy_bonds", "energy_core", "enthalpy",
            "iterations", "termination", "certified", "negative_modes", "force_max", "torque_max",
            "residual_relative", "wall_seconds", "layer_twists"]
    with open(os.path.join(HERE, "results.csv"), "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        for rows in list(runs.values()) + list(singles.values()):
            for r in rows:
                w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})

    order = ["explicit_paper", "explicit_paper_missing", "explicit_paper_slab", "explicit_constant", "explicit_tight", "newton",
             "newton_missing", "explicit_paper_box3.5", "newton_box3.5"]
    names = [n for n in order if n in runs] + [n for n in runs if n not in order]

    def near(rows, target):
        """The snapshot whose P_eq is nearest to target (log scale)."""
        rr = [r for r in rows[1:] if r["P_eq"] > 0]
        return min(rr, key=lambda r: abs(np.log(r["P_eq"] / target)))

    def tw(r):
        return f"{r['twist']:.0f}/{r['twist_max']:.0f}"
    md = ["Shapes (H, tilt, bend in 2a; twist = mean/max |layer twist| in deg; E_b = bond energy in E_o;",
          "P_eq = P A / (3 pi a^2) in P_o, the load per end sphere):", "",
          "| run | E_b initial -> first P | first P: P_eq, H, twist, tilt | P_eq ~ 1: H, twist, tilt, bend, E_b |",
          "|---|---|---|---|"]
    for name in names:
        rows = runs[name]
        s1 = rows[1]
        r1 = near(rows, 1.0)
        md.append(f"| {name} | {rows[0].get('energy_bonds', float('nan')):.0f} -> {s1['energy_bonds']:.1f} | "
                  f"{s1['P_eq']:.2g}, {s1['H']:.2f}, {tw(s1)}, {s1['tilt']:.2f} | "
                  f"{r1['P_eq']:.2g}: {r1['H']:.2f}, {tw(r1)}, {r1['tilt']:.2f}, {r1['bend']:.2f}, "
                  f"{r1['energy_bonds']:.1f} |")
    md += ["", "Events (the largest drop of H between two successive pressures; the last pressure; "
           "image = largest number of contacts with the column's own periodic copy):", "",
           "| run | largest H drop: at P_eq, H before -> after | last: P_eq, H, twist, tilt, bend | image | "
           "solver: steps per pressure, stop |", "|---|---|---|---|---|"]
    for name in names:
        rows = runs[name]
        last = rows[-1]
        drops = [(rows[i - 1]["H"] - rows[i]["H"], i) for i in range(2, len(rows))]
        dH, i = max(drops) if drops else (0, 1)
        it = [int(r["iterations"]) for r in rows[1:]]
        term = sorted({int(r["termination"]) for r in rows[1:]})
        tnames = {0: "converged", 1: "step cap", 2: "stalled", 3: "failure"}
        drop = (f"{rows[i]['P_eq']:.2g}, {rows[i-1]['H']:.2f} -> {rows[i]['H']:.2f}" if dH > 0.05
                else f"none (H {min(r['H'] for r in rows[1:]):.2f}..{max(r['H'] for r in rows[1:]):.2f})")
        md.append(f"| {name} | {drop} | {last['P_eq']:.2g}, {last['H']:.2f}, {tw(last)}, {last['tilt']:.2f}, "
                  f"{last['bend']:.2f} | {max(r['image'] for r in rows)} | {min(it)}..{max(it)}, "
                  f"{'/'.join(tnames[t] for t in term)} |")

    if singles:
        tnames = {0: "converged", 1: "step cap", 2: "stalled", 3: "failure"}
        md += ["", "Newton from scratch at one load (the prism relaxed and loaded in one minimisation):", "",
               "| P_eq | H | twist | tilt | bend | E_b | stop | largest residual force [k 2a] | negative modes |",
               "|---|---|---|---|---|---|---|---|---|"]
        for name, rows in sorted(singles.items(), key=lambda kv: kv[1][1]["P_eq"]):
            r = rows[1]
            md.append(f"| {r['P_eq']:.0e} | {r['H']:.2f} | {tw(r)} | {r['tilt']:.2f} | {r['bend']:.2f} | "
                      f"{r['energy_bonds']:.2f} | {tnames[int(r['termination'])]} | {r['force_max']:.1e} | "
                      f"{int(r['negative_modes'])} |")

    pair_files = [os.path.join(OUT, f"pair_{s}.h5") for s in ("newton", "explicit_tight", "explicit_paper")]
    if all(os.path.exists(p) for p in pair_files):
        pr = pair_analysis(*pair_files)
        md += ["", "Two spheres bonded at contact (bonds.mode = permanent, P/P_o = 1e-8, box 5 x 5):", "",
               "| state | E_bonds [E_o] | centre distance [2a] | bond lengths [2a] | steps | note |",
               "|---|---|---|---|---|---|",
               f"| at contact, as created ({pr['bonds']} bonds) | {pr['E_contact']:.3f} | 1.000 | | | every bond shorter than l_o = 0.5 |",
               f"| paper's reading: gap l_E = l_o - l_a/2 = {pr['gap_E']:.2f}, no rotation | {pr['E_at_lE']:.3f} | {1+pr['gap_E']:.3f} | | | axial minimum at gap {pr['gap_axial_min']:.3f}, E = {pr['E_axial_min']:.3f}; not stationary (lateral force {pr['lateral_force']:.2f}, torque/a {pr['torque']:.2f} k 2a); transverse stiffness sum k (1 - l_o/l) = {pr['K_transverse']:.1f} k (axial K_o = {pr['K_axial']:.0f} k); Hessian eigenvalues {pr['hessian_eigs'][0]:.0f}, {pr['hessian_eigs'][1]:.0f} E_o/(2a)^2 (the two shear directions) |",
               f"| lateral shear from there, no rotation, gap re-optimised, no overlap | {np.min(pr['shear_scan'][1]):.3f} | 1.000 | | | at shear {pr['shear_scan'][0][int(np.argmin(pr['shear_scan'][1]))]:.2f}: sliding alone takes most of the energy out |"]
        for name, label in (("newton", "Newton"), ("explicit_tight", "explicit, stop 1e-7"),
                            ("explicit_paper", "explicit, paper's rule")):
            d = pr[name]
            md.append(f"| {label} | {d['E']:.3f} | {d['centre_distance']:.4f} | {d['l_min']:.3f}..{d['l_max']:.3f} "
                      f"(mean {d['l_mean']:.3f}) | {d['steps']} | relative rotation {d['relative_rotation']:.1f} deg, "
                      f"contact point moved {d['contact_shift']:.1f} deg on sphere 0, residual force {d['force_max']:.2g} |")
        with open(os.path.join(HERE, "pair.csv"), "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["state", "E_bonds_Eo", "centre_distance", "l_min", "l_max", "l_mean", "steps",
                        "relative_rotation_deg", "force_max"])
            w.writerow(["contact", f"{pr['E_contact']:.4f}", "1", "", "", "", "", "", ""])
            w.writerow(["paper_gap_lE", f"{pr['E_at_lE']:.4f}", f"{1+pr['gap_E']:.4f}", "", "", "", "", "", ""])
            w.writerow(["axial_minimum", f"{pr['E_axial_min']:.4f}", f"{1+pr['gap_axial_min']:.4f}", "", "", "", "",
                        "", ""])
            for name in ("newton", "explicit_tight", "explicit_paper"):
                d = pr[name]
                w.writerow([name, f"{d['E']:.4f}", f"{d['centre_distance']:.4f}", f"{d['l_min']:.4f}",
                            f"{d['l_max']:.4f}", f"{d['l_mean']:.4f}", d["steps"], f"{d['relative_rotation']:.2f}",
                            f"{d['force_max']:.3g}"])
        print("hessian eigenvalues at the axial minimum [E_o/(2a)^2, dof: translations in 2a, rotation vectors]:",
              np.round(pr["hessian_eigs"], 3))
        ss, es, gs_ = pr["shear_scan"]
        i = int(np.argmin(es))
        print(f"shear scan: E(0) = {es[0]:.3f}, min E = {es[i]:.3f} E_o at shear {ss[i]:.2f}, gap {gs_[i]:.3f}")
    with open(os.path.join(HERE, "results.md"), "w") as fh:
        fh.write("\n".join(md) + "\n")
    print("\n".join(md))


if __name__ == "__main__":
    main()
