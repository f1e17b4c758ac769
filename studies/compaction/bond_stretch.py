#!/usr/bin/env python3
"""How far are bonds from breaking? For each snapshot of a compaction, the bond lengths l (pin to
pin, from the stored positions, orientations, pins and bond images) against l_o and l_max.
Usage: /usr/bin/python3 studies/compaction/bond_stretch.py out/fig8_Ed9_s1.h5 [snapshot ...]
Prints P/P_o, bonds, the largest l / l_max, the 99th percentile, and the fractions compressed
(l < l_o) and stretched past 2 l_o.
"""
import sys
import tomllib

import h5py
import numpy as np

A = 0.5  # sphere radius in units of 2a


def rotate(q, v):
    """Rotates vectors v (n, 3) by unit quaternions q (n, 4) stored w, x, y, z."""
    w, u = q[:, :1], q[:, 1:]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def bond_lengths(f, k):
    g = f[f"snapshots/{k}"]
    x, q = np.array(g["position"]), np.array(g["orientation"])
    bonds = np.array(g["bonds"])
    if len(bonds) == 0:
        return np.zeros(0)
    image = np.array(g["bond_image"]) if "bond_image" in g else np.zeros((len(bonds), 3))
    box = np.array(g.attrs["box"])
    periodic = np.array([1.0, 1.0, float(g.attrs["periodic_z"])])
    pins = np.array(f["pins"])
    i, p, j, r = bonds.T
    pin_i = x[i] + A * rotate(q[i], pins[i, p])
    pin_j = x[j] + image * box * periodic + A * rotate(q[j], pins[j, r])
    return np.linalg.norm(pin_j - pin_i, axis=1)


def main():
    path = sys.argv[1]
    with h5py.File(path, "r") as f:
        scene = f.attrs["scene"]
        scene = tomllib.loads(scene.decode() if isinstance(scene, bytes) else scene)
        l_o = scene["bonds"]["l_o"]
        l_max = l_o * (1.0 + np.sqrt(scene["bonds"]["fragility"]))
        count = int(f["snapshots"].attrs["count"])
        picks = [int(s) for s in sys.argv[2:]] or sorted({1, count // 3, 2 * count // 3, count - 1})
        print(f"# {path}: l_o = {l_o}, l_max = {l_max:.4g} [2a]")
        print(f"{'snap':>5} {'P/P_o':>9} {'bonds':>7} {'max l/l_max':>12} {'p99 l/l_max':>12} {'l<l_o':>7} {'l>2l_o':>7}")
        for k in picks:
            l = bond_lengths(f, k)
            p = f[f"snapshots/{k}"].attrs["pressure"]
            if len(l) == 0:
                print(f"{k:5d} {p:9.3g} {0:7d}")
                continue
            print(f"{k:5d} {p:9.3g} {len(l):7d} {l.max() / l_max:12.3f} {np.percentile(l, 99) / l_max:12.3f} "
                  f"{np.mean(l < l_o):7.3f} {np.mean(l > 2 * l_o):7.3f}")


if __name__ == "__main__":
    main()
