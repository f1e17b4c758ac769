"""Steinhardt bond-orientational order Q6 (Steinhardt, Nelson, Ronchetti, Phys. Rev. B 28, 784 (1983)):
about 0.575 for fcc, 0.485 for hcp, near 0 (global, up to a finite-size bias of order bonds^-1/2)
for a disordered packing. Shared by studies/jamming and studies/compaction; lengths in 2a = 1.
  /usr/bin/python3 studies/lib/bond_order.py --check          the fcc check (0.5745)
  /usr/bin/python3 studies/lib/bond_order.py <run>.h5 [every]  Q6 along a compaction (pistons)
"""
import math

import numpy as np
from scipy.special import sph_harm


def bond_order_q6(pos, box, cutoff=1.2):
    """Global Q6 over neighbour bonds (centre distance < cutoff, minimum image along the periodic
    axes: box[k] > 0; box[k] <= 0 or infinite is an open axis) and the mean local q6 of the spheres."""
    box = np.asarray(box, dtype=float)
    periodic = np.isfinite(box) & (box > 0)
    length = np.where(periodic, box, 1.0)
    n = len(pos)
    bi, bv = [], []
    for i in range(n - 1):
        d = pos[i + 1:] - pos[i]
        d -= periodic * length * np.round(d / length)
        r = np.sqrt((d * d).sum(axis=1))
        k = np.nonzero(r < cutoff)[0]
        bi.append(np.stack([np.full(len(k), i), k + i + 1], axis=1))
        bv.append(d[k] / r[k, None])
    b = np.concatenate(bi)
    v = np.concatenate(bv)
    polar = np.arccos(np.clip(v[:, 2], -1, 1))
    azim = np.arctan2(v[:, 1], v[:, 0])
    Y = np.array([sph_harm(m, 6, azim, polar) for m in range(-6, 7)])  # (13, bonds); Y(-u) = Y(u) for l = 6
    Q6 = math.sqrt(4 * math.pi / 13 * np.sum(np.abs(Y.mean(axis=1)) ** 2))
    qlm = np.zeros((13, n), complex)
    cnt = np.zeros(n)
    for col in (0, 1):
        np.add.at(qlm.T, b[:, col], Y.T)
        np.add.at(cnt, b[:, col], 1)
    ok = cnt > 0
    q6 = np.sqrt(4 * math.pi / 13 * np.sum(np.abs(qlm[:, ok] / cnt[ok]) ** 2, axis=0))
    return Q6, float(q6.mean())


def fcc_check():
    """A 4 x 4 x 4 fcc crystal, periodic: Q6 must be the textbook 0.575."""
    cell = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    a = math.sqrt(2.0)  # nearest neighbours at 1
    pos = np.array([(np.array([i, j, k]) + c) * a for i in range(4) for j in range(4) for k in range(4) for c in cell])
    return bond_order_q6(pos, np.full(3, 4 * a))


def piston_q6(position, box):
    """Global Q6 of a sediment between pistons: periodic in x and y (box[0], box[1]), open along z."""
    return bond_order_q6(position, np.array([box[0], box[1], np.inf]))[0]


def file_series(path, every=1):
    """(snapshot, P/P_o, phi, Q6) of an oedo run file, every `every`-th snapshot and the last; the
    box is periodic in x and y, open along z (pistons). Readable while a run writes the file."""
    import h5py
    with h5py.File(path, "r", locking=False) as f:
        keys = sorted(f["snapshots"].keys(), key=int)
        for k in keys[::every] + ([keys[-1]] if (len(keys) - 1) % every else []):
            g = f["snapshots"][k]
            yield int(k), g.attrs.get("pressure", 0.0), g.attrs.get("phi", np.nan), piston_q6(g["position"][:], g.attrs["box"])


if __name__ == "__main__":
    import sys
    if len(sys.argv) < 2 or sys.argv[1] == "--check":
        print("fcc Q6 = %.4f, mean q6 = %.4f (expected 0.5745)" % fcc_check())
    else:  # bond_order.py <run>.h5 [every]
        print("snapshot  P/P_o       phi      Q6")
        for k, p, phi, q in file_series(sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 1):
            print("%8d  %-10.4g  %.4f  %.3f" % (k, p, phi, q))
