"""Eq. (5)'s disruptive pressure against where oedo's sediments break their bonds (issue 4, item 2).

P*_dis / P_o = (n_t l_a / (2 . 2a)) (sqrt(E_d/E_o) - l_a / 2 l_o), with l_a = l_o = a = 1/2 [2a]:
the load per sphere at which a bundle of n_t l_a / 4a bonds reaches F_max (studies/two_spheres).
Reads results.csv (one row per run and pressure step) and writes disruptive.md: per run, P*_dis,
the first pressure at which a bond breaks, the pressure by which half of the run's breaks have
happened, and how many of the bonds break in all.
    /usr/bin/python3 studies/compaction/disruptive.py
"""
import collections
import csv
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))
L_A = L_O = 0.5  # l_a = l_o [2a]
# The cases of Figs. 5 and 8 between pistons, with their fragility and pin count.
CASES = {
    "fig5_Ed1_N256_nt200": (1, 200), "fig5_Ed1_N512_nt200": (1, 200), "fig5_Ed1_N512_nt300": (1, 300),
    "fig5_Ed1_N512_nt400": (1, 400), "fig8_Ed4_s1": (4, 200), "fig8_Ed4_s2": (4, 200),
    "fig8_Ed9_s1": (9, 200), "fig8_Ed9_s2": (9, 200), "fig8_Ed360_s1": (360, 200), "fig8_Ed360_s2": (360, 200),
    "fig8_Ed10000_s1": (1e4, 200), "fig8_Ed10000_s2": (1e4, 200),
    "fig8_Ed0.04_cap40_s1": (0.04, 200), "fig8_Ed0.04_cap40_s2": (0.04, 200),
}


def p_dis(fragility, n_t):
    return n_t * L_A / 2 * (math.sqrt(fragility) - L_A / (2 * L_O))


def breakage(steps):
    pressures = [float(r["pressure"]) for r in steps]
    broken = [float(r["bonds_broken"]) for r in steps]
    total = sum(broken)
    first = next((p for p, b in zip(pressures, broken) if b > 0), None)
    half, running = None, 0.0
    for p, b in zip(pressures, broken):
        running += b
        if total > 0 and running >= total / 2:
            half = p
            break
    return first, half, total, float(steps[0]["bonds"]), pressures[-1]


def main():
    rows = collections.defaultdict(list)
    with open(os.path.join(HERE, "results.csv")) as f:
        for r in csv.DictReader(f):
            rows[r["case"]].append(r)
    out = ["# Eq. (5) against oedo's bond breakage (written by disruptive.py from results.csv)", "",
           "| case | E_d/E_o | n_t | P*_dis/P_o (Eq. 5) | first break at P/P_o | half the breaks by P/P_o | "
           "bonds broken / bonds after the first pressure | last P/P_o |", "|---|---|---|---|---|---|---|---|"]
    fmt = lambda p: "-" if p is None else f"{p:.3g}"
    for case, (fragility, n_t) in CASES.items():
        if case not in rows:
            continue
        first, half, total, bonds, last = breakage(rows[case])
        dis = p_dis(fragility, n_t)
        dis_text = f"{dis:.3g}" if dis > 0 else f"{dis:.3g} (fragile: Eq. 5 does not apply)"
        out.append(f"| {case} | {fragility:g} | {n_t} | {dis_text} | {fmt(first)} | {fmt(half)} | "
                   f"{total:.0f} / {bonds:.0f} | {last:.3g} |")
    with open(os.path.join(HERE, "disruptive.md"), "w") as f:
        f.write("\n".join(out) + "\n")
    print("\n".join(out))


if __name__ == "__main__":
    main()
