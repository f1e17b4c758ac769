#!/usr/bin/env python3
"""Copies an oedo run file, keeping only its first K pressure steps, so that `oedo run --resume`
replays step K (the (K+1)-th pressure) from the state stored after step K-1 (snapshot K).
Usage: /usr/bin/python3 studies/lib/cut_back.py SRC DST K
  SRC  an oedo run output (HDF5); it is only read
  DST  the copy to write (must not exist); written as DST.partial, renamed when complete
  K    steps to keep, 0 <= K <= the steps in SRC (0: only the initial state)
Then e.g. `oedo run -v --resume DST --stop-after 1` reruns that one step with its per-pass log.
The scene stays the one stored in DST's root attribute `scene` (resume refuses --set).
"""
import os
import shutil
import sys

import h5py


def fail(message):
    sys.exit(f"cut_back.py: {message}")


def cut_back(src, dst, keep):
    with h5py.File(src, "r") as f:
        rows = len(f["steps"]["pressure"])
    if not 0 <= keep <= rows:
        fail(f"K = {keep}: must be in [0, {rows}], the steps stored in {src}")
    partial = dst + ".partial"
    try:
        shutil.copyfile(src, partial)
        with h5py.File(partial, "r+") as f:
            steps = f["steps"]
            for column in steps.values():
                if isinstance(column, h5py.Dataset):
                    column.resize((keep,) + column.shape[1:])
            if "rows" in steps.attrs:
                steps.attrs["rows"] = keep
            snapshots = f["snapshots"]
            for name in [n for n in snapshots if n.isdigit() and int(n) > keep]:
                del snapshots[name]
            snapshots.attrs["count"] = keep + 1
    except BaseException:
        # A copy cut short (a full disk, Ctrl-C) must not be left behind to be resumed.
        if os.path.exists(partial):
            os.remove(partial)
        raise
    os.replace(partial, dst)


def main(argv):
    if len(argv) != 4:
        sys.exit(__doc__)
    src, dst = argv[1], argv[2]
    try:
        keep = int(argv[3])
    except ValueError:
        fail(f"K = {argv[3]!r}: must be an integer")
    if not os.path.isfile(src):
        fail(f"SRC = {src}: no such file")
    if os.path.exists(dst) or os.path.abspath(dst) == os.path.abspath(src):
        fail(f"DST = {dst}: exists already (or is SRC); choose a new path")
    cut_back(src, dst, keep)
    print(f"wrote {dst}: the first {keep} steps of {src}")


if __name__ == "__main__":
    main(sys.argv)
