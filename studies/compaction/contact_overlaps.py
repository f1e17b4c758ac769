#!/usr/bin/env python3
"""How close do the contacts sit to the core's hard limit? For each snapshot of a compaction, the
overlaps delta = 2a - r of the sphere pairs in contact (minimum image across the periodic x and y),
in units of the hard limit delta_max = a/10.
Usage: /usr/bin/python3 studies/compaction/contact_overlaps.py out/fig8_Ed9_s1.h5 [snapshot ...]
Prints P/P_o, phi, contacts per sphere, the mean and median overlap / delta_max, and the shares of
contacts within 10 % and 1 % of the limit. Default snapshot: the last one.
"""
import sys

import h5py
import numpy as np

from volume import A_RADIUS, DELTA_MAX, overlapping_pairs


def overlaps(snapshot):
    x = snapshot["position"][:]
    _, r, _ = overlapping_pairs(x, snapshot.attrs["box"])
    return len(x), 2.0 * A_RADIUS - r


def main(argv):
    if len(argv) < 2:
        sys.exit(__doc__)
    with h5py.File(argv[1], "r", locking=False) as f:
        snapshots = f["snapshots"]
        keys = argv[2:] or [max((k for k in snapshots if k.isdigit()), key=int)]
        print("snapshot  P/P_o     phi     contacts/sphere  mean  median  >0.9   >0.99  (overlap / delta_max)")
        for key in keys:
            g = snapshots[key]
            n, c = overlaps(g)
            u = c / DELTA_MAX
            print(f"{key:>8}  {g.attrs['pressure']:<8.4g}  {g.attrs['phi']:.4f}  {2 * len(c) / n:15.2f}  "
                  f"{u.mean():.3f} {np.median(u):.3f}  {(u > 0.9).mean():.3f}  {(u > 0.99).mean():.3f}")


if __name__ == "__main__":
    main(sys.argv)
