#!/usr/bin/env python3
"""Accuracy against cost (issue 4 item 8): reads out/ (run.sh), writes results.csv and results.md.

Per setting (solver + tolerance): CPU (sum of the /steps cpu_seconds column, median over the repeats),
the relative residual over the 21 pressures (worst, median), the deviation of phi(P), bonds and
contacts from the tight Newton reference (newton, tolerance 1e-12, seed 1), and the difference of
the final structure from the reference's (RMS displacement of the sphere centres after removing the
mean lateral shift, heights taken from the bottom piston; the share of bonded sphere pairs that are
not the reference's). Units: lengths 2a, pressures P_o, residuals relative to pi a^2 P.
"""
import csv
import math
import os
import sys

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "out")
REF = "newton_1e-12"
A = 0.5                      # sphere radius [2a]
DELTA_MAX = A / 10           # hard limit of the overlap


def load_runs():
    rows = list(csv.DictReader(open(os.path.join(OUT, "runs.tsv")), delimiter="\t"))
    runs = {}
    for r in rows:
        runs.setdefault(r["name"], []).append(r)
    return runs


def steps(path):
    with h5py.File(path, "r") as f:
        return {k: f["steps"][k][:] for k in f["steps"]}


def snapshot(path, k=-1):
    with h5py.File(path, "r") as f:
        keys = sorted(f["snapshots"].keys(), key=int)
        g = f["snapshots"][keys[k]]
        return {
            "position": g["position"][:],
            "bonds": g["bonds"][:],
            "box": g.attrs["box"][:],
            "wall_bottom": float(g.attrs["wall_bottom"]),
            "wall_top": float(g.attrs["wall_top"]),
        }


def scene_value(path, key):
    """A value of the scene stored in the file's header (TOML text), by its dotted key."""
    with h5py.File(path, "r") as f:
        text = f.attrs["scene"]
    text = text.decode() if isinstance(text, bytes) else str(text)
    section, name = key.split(".") if "." in key else ("", key)
    current = ""
    for line in text.splitlines():
        line = line.split("#")[0].strip()
        if line.startswith("["):
            current = line.strip("[]")
        elif "=" in line and current == section and line.split("=")[0].strip() == name:
            return line.split("=", 1)[1].strip().strip('"')
    raise KeyError(key)


def bonded_pairs(bonds):
    i, j = bonds[:, 0], bonds[:, 2]
    return set(zip(np.minimum(i, j).tolist(), np.maximum(i, j).tolist()))


def structure_difference(s, r):
    """RMS centre displacement [2a] between two final snapshots of the same spheres: lateral
    differences by minimum image with the mean lateral shift removed, heights from the bottom piston."""
    L = r["box"][:2]
    d = s["position"] - r["position"]
    dxy = d[:, :2]
    for _ in range(3):  # minimum image, remove the mean shift, and again (the shift may cross an image)
        dxy = dxy - L * np.round(dxy / L)
        dxy = dxy - dxy.mean(axis=0)
    dz = (s["position"][:, 2] - s["wall_bottom"]) - (r["position"][:, 2] - r["wall_bottom"])
    return float(np.sqrt(np.mean(np.sum(dxy**2, axis=1) + dz**2)))


def main():
    runs = load_runs()
    if REF not in runs:
        sys.exit("analyse.py: no reference run out/%s_r1.h5: run run.sh first" % REF)
    ref_file = os.path.join(OUT, REF + "_r1.h5")
    ref = steps(ref_file)
    ref_snap = snapshot(ref_file)
    ref_pairs = bonded_pairs(ref_snap["bonds"])
    pressure = ref["pressure"]

    # The explicit stepper's stability cap alpha_max = 1 / (12 (k_c + k n_t l_a / 4a)) (k = 1): with
    # alpha = alpha_max the displacement rule d fires once every force is below d / alpha_max, a
    # relative residual d / (alpha_max pi a^2 P) (pi a^2 P_o = k l_o).
    fr = float(scene_value(ref_file, "bonds.fragility"))
    l_o = float(scene_value(ref_file, "bonds.l_o"))
    l_a = float(scene_value(ref_file, "bonds.l_a"))
    n_t = int(scene_value(ref_file, "system.n_t"))
    c_core = float(scene_value(ref_file, "core.c_core"))
    E_o = l_o**2 / 2
    k_c = c_core * fr * E_o / A**2
    alpha_max = 1.0 / (12.0 * (k_c + n_t * l_a / (4 * A)))
    load_unit = l_o  # pi a^2 P_o

    results = []
    per_step = {}
    for name, reps in runs.items():
        r0 = reps[0]
        group = r0.get("group", "sweep")
        files = [os.path.join(OUT, "%s_r%s.h5" % (name, r["repeat"])) for r in reps if r["exit"] in ("0", "3")]
        if not files:
            results.append({"name": name, "group": group, "solver": r0["solver"], "knob": r0["knob"],
                            "value": r0["value"], "seed": r0["seed"], "exit": r0["exit"]})
            continue
        st = steps(files[0])
        cpus = [float(np.sum(steps(f)["cpu_seconds"])) for f in files]
        identical = all(np.array_equal(steps(f)["phi"], st["phi"]) and
                        np.array_equal(steps(f)["bonds"], st["bonds"]) for f in files[1:])
        snap = snapshot(files[0])
        res = st["residual_relative"]
        tol = float(r0["value"]) if r0["knob"] == "tolerance" else float("nan")
        same_sample = r0["seed"] == "1" and group != "diagnostic"
        P = st["pressure"]
        force_rel = st["force_max"] / (load_unit * P)
        torque_rel = st["torque_max"] / (A * load_unit * P)
        row = {
            "name": name, "group": group, "solver": r0["solver"], "knob": r0["knob"], "value": r0["value"], "seed": r0["seed"],
            "exit": r0["exit"], "repeats": len(files), "identical_repeats": int(identical),
            "cpu_median_s": float(np.median(cpus)), "cpu_min_s": min(cpus), "cpu_max_s": max(cpus),
            "process_cpu_s": float(np.median([float(r["process_cpu_s"]) for r in reps if r["exit"] in ("0", "3")])),
            "res_worst": float(np.max(res)), "res_median": float(np.median(res)),
            "force_rel_worst": float(np.max(force_rel)), "torque_rel_worst": float(np.max(torque_rel)),
            "steps_over_tol": int(np.sum(res > tol)) if tol == tol else "",
            "steps_at_floor": int(np.sum((st["residual_floor"] > 0) & (res > tol))) if tol == tol else "",
            "termination_nonzero": int(np.sum(st["termination"] != 0)),
            "cap_hits": int(np.sum(st["termination"] == 1)),
            "not_settled": int(np.sum(st["settled"] == 0)),
            "uncertified": int(np.sum(st["certified"] == 0)) if r0["solver"] == "newton" else "",
            "iterations": int(np.sum(st["iterations"])),
            "dphi_max": float(np.max(np.abs(st["phi"] - ref["phi"]))),
            "phi_final": float(st["phi"][-1]),
            "dphi_final": float(st["phi"][-1] - ref["phi"][-1]),
            "bonds_final": int(st["bonds"][-1]), "dbonds_final": int(st["bonds"][-1] - ref["bonds"][-1]),
            "dbonds_max": int(np.max(np.abs(st["bonds"] - ref["bonds"]))),
            "broken": int(np.sum(st["bonds_broken"])),
            "dbroken": int(np.sum(st["bonds_broken"]) - np.sum(ref["bonds_broken"])),
            "created": int(np.sum(st["bonds_created"])),
            "dzc_max": float(np.max(np.abs(st["contacts_per_particle"] - ref["contacts_per_particle"]))),
            "dzc_final": float(st["contacts_per_particle"][-1] - ref["contacts_per_particle"][-1]),
            "dheight_final": float(st["height"][-1] - ref["height"][-1]),
            "max_overlap": float(np.max(st["max_overlap"])),
            "height_min": float(np.min(st["height"])), "phi_max": float(np.max(st["phi"])),
        }
        if same_sample:
            pairs = bonded_pairs(snap["bonds"])
            row["rms_displacement"] = structure_difference(snap, ref_snap)
            row["pairs_not_ref"] = 1.0 - len(pairs & ref_pairs) / len(pairs | ref_pairs)
        else:
            row["rms_displacement"] = ""
            row["pairs_not_ref"] = ""
        if r0["solver"] == "explicit":
            d = float(r0["value"])
            predicted = d / (alpha_max * load_unit * P)
            row["rule_residual_median"] = float(np.median(predicted))
            # steps whose force residual is more than twice what the rule allows: moves kept small
            # by something else than small forces (the hard limit, see results.md)
            row["steps_over_rule"] = int(np.sum(force_rel > 2 * predicted))
        results.append(row)
        per_step[name] = {"pressure": P, "phi": st["phi"], "residual": res, "force_rel": force_rel,
                          "torque_rel": torque_rel, "iterations": st["iterations"], "termination": st["termination"],
                          "max_overlap": st["max_overlap"], "bonds": st["bonds"], "cpu": st["cpu_seconds"]}

    # self-convergence: the deviation from the next tighter setting of the same solver
    order = {"newton": ["1e-2", "1e-4", "1e-6", "1e-8", "1e-10", "1e-12"],
             "lbfgs": ["1e-2", "1e-4", "1e-6", "1e-8", "1e-10"],
             "explicit": ["5e-3", "1e-3", "1e-4", "1e-5"]}
    byname = {r["name"]: r for r in results}
    for solver, values in order.items():
        for a, b in zip(values[:-1], values[1:]):
            na, nb = "%s_%s" % (solver, a), "%s_%s" % (solver, b)
            if na in per_step and nb in per_step:
                byname[na]["dphi_max_next_tighter"] = float(np.max(np.abs(per_step[na]["phi"] - per_step[nb]["phi"])))
                byname[na]["rms_next_tighter"] = structure_difference(snapshot(os.path.join(OUT, na + "_r1.h5")),
                                                                      snapshot(os.path.join(OUT, nb + "_r1.h5")))

    # the Pareto front in (CPU, max |dphi|) among the seed-1 settings other than the reference
    cand = [r for r in results if r.get("group") == "sweep" and r["name"] != REF and "cpu_median_s" in r]
    for r in cand:
        r["front"] = int(not any(o is not r and o["cpu_median_s"] <= r["cpu_median_s"] and o["dphi_max"] <= r["dphi_max"]
                                 and (o["cpu_median_s"] < r["cpu_median_s"] or o["dphi_max"] < r["dphi_max"])
                                 for o in cand))

    sample = [r for r in results if r.get("group") == "sample" and "dphi_max" in r]
    # perturbation tests: each against its unperturbed twin (the name before "_dP")
    perturbed = []
    for r in results:
        if r.get("group") == "perturbed" and "dphi_max" in r:
            twin = r["name"].split("_dP")[0]
            a, b = per_step[r["name"]], per_step[twin]
            perturbed.append({
                "name": r["name"], "twin": twin, "eps": r["name"].split("_dP")[1],
                "dphi_max": float(np.max(np.abs(a["phi"] - b["phi"]))),
                "dphi_first": float(abs(a["phi"][0] - b["phi"][0])),
                "rms": structure_difference(snapshot(os.path.join(OUT, r["name"] + "_r1.h5")),
                                            snapshot(os.path.join(OUT, twin + "_r1.h5"))),
                "pairs": 1.0 - len(bonded_pairs(snapshot(os.path.join(OUT, r["name"] + "_r1.h5"))["bonds"]) &
                                   bonded_pairs(snapshot(os.path.join(OUT, twin + "_r1.h5"))["bonds"])) /
                         len(bonded_pairs(snapshot(os.path.join(OUT, r["name"] + "_r1.h5"))["bonds"]) |
                             bonded_pairs(snapshot(os.path.join(OUT, twin + "_r1.h5"))["bonds"])),
                "dbroken": r["broken"] - byname[twin]["broken"],
                "dbonds_final": r["bonds_final"] - byname[twin]["bonds_final"],
            })
    with open(os.path.join(HERE, "perturbation.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["name", "twin", "eps", "dphi_first", "dphi_max", "rms", "pairs", "dbroken",
                                          "dbonds_final"])
        w.writeheader()
        for p in perturbed:
            w.writerow({k: ("%.6g" % v if isinstance(v, float) else v) for k, v in p.items()})

    columns = ["name", "group", "solver", "knob", "value", "seed", "exit", "repeats", "identical_repeats", "cpu_median_s",
               "cpu_min_s", "cpu_max_s", "process_cpu_s", "iterations", "res_worst", "res_median", "force_rel_worst",
               "torque_rel_worst", "steps_over_tol", "steps_at_floor", "termination_nonzero", "cap_hits", "not_settled", "uncertified",
               "rule_residual_median", "steps_over_rule", "dphi_max", "phi_final", "dphi_final", "bonds_final",
               "dbonds_final", "dbonds_max", "broken", "dbroken", "created", "dzc_max", "dzc_final", "dheight_final",
               "rms_displacement", "pairs_not_ref", "dphi_max_next_tighter", "rms_next_tighter", "max_overlap", "height_min", "phi_max", "front"]
    with open(os.path.join(HERE, "results.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns, extrasaction="ignore")
        w.writeheader()
        for r in results:
            w.writerow({k: ("%.6g" % v if isinstance(v, float) else v) for k, v in r.items()})
    np.savez(os.path.join(OUT, "per_step.npz"), **{"%s__%s" % (n, k): v for n, d in per_step.items() for k, v in d.items()})

    def g(v, fmt="%.2g"):
        if v == "" or v is None or (isinstance(v, float) and math.isnan(v)):
            return ""
        return fmt % v if isinstance(v, float) else str(v)

    md = []
    md.append("# Accuracy against cost: results (written by analyse.py)\n")
    md.append("Reference: `%s` (newton, tolerance 1e-12, seed 1): final phi = %.4f, %d bonds, %d broken "
              "over the protocol, %.1f contacts per particle, CPU %.2f s.\n" %
              (REF, ref["phi"][-1], ref["bonds"][-1], np.sum(ref["bonds_broken"]), ref["contacts_per_particle"][-1],
               byname[REF]["cpu_median_s"]))
    md.append("CPU: sum of the `cpu_seconds` column (solver steps), median over `rep` repeats (bit-identical "
              "results: `same` = 1). res: `residual_relative` over the 21 pressures. dphi: max over P of "
              "|phi - phi_ref|. bonds, broken: at the last pressure / summed over the protocol, minus the "
              "reference's. z_c: contacts per particle, largest |difference| over P. rms: RMS displacement of "
              "the centres at P = 100 after removing the mean lateral shift [2a]. pairs: share of bonded sphere "
              "pairs not shared with the reference (1 - Jaccard). cap: pressures that hit the iteration/step cap. "
              "front: on the CPU-dphi Pareto front.\n")
    md.append("| setting | rep | same | CPU [s] | res worst | res median | cap | dphi max | phi(100) | d bonds | "
              "d broken | z_c max diff | rms [2a] | pairs | front |")
    md.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in results:
        if r.get("group") not in ("sweep", "sample"):
            continue
        if "cpu_median_s" not in r:
            md.append("| %s | exit %s | | | | | | | | | | | | | |" % (r["name"], r["exit"]))
            continue
        md.append("| %s | %d | %d | %s | %.1e | %.1e | %d | %s | %.3f | %+d | %+d | %.2f | %s | %s | %s |" % (
            r["name"], r["repeats"], r["identical_repeats"], g(r["cpu_median_s"], "%.3g"), r["res_worst"],
            r["res_median"], r["cap_hits"], ("%.3f" % r["dphi_max"]) if r["dphi_max"] >= 1e-3 else ("%.0e" % r["dphi_max"]),
            r["phi_final"], r["dbonds_final"], r["dbroken"],
            r["dzc_max"], g(r["rms_displacement"], "%.2f"), g(r["pairs_not_ref"], "%.2f"),
            {1: "yes", 0: ""}.get(r.get("front"), "")))
    md.append("")
    md.append("## Self-convergence: each setting against the next tighter one of the same solver\n")
    md.append("| setting | next tighter | dphi max | rms [2a] |")
    md.append("|---|---|---|---|")
    for solver, values in order.items():
        for a, b in zip(values[:-1], values[1:]):
            r = byname.get("%s_%s" % (solver, a))
            if r and "dphi_max_next_tighter" in r:
                md.append("| %s | %s_%s | %.1e | %.2f |" % (r["name"], solver, b, r["dphi_max_next_tighter"],
                                                          r["rms_next_tighter"]))
    md.append("")
    md.append("## Sample-to-sample yardstick: the reference for other seeds (other sediments)\n")
    md.append("| setting | dphi max against seed 1 | phi(100) | bonds(100) | broken |")
    md.append("|---|---|---|---|---|")
    for r in sample:
        md.append("| %s | %.3f | %.3f | %d | %d |" % (r["name"], r["dphi_max"], r["phi_final"], r["bonds_final"], r["broken"]))
    md.append("")
    md.append("## Perturbation tests: every pressure times 1 + eps, against the unperturbed run\n")
    md.append("| run | against | eps | dphi at P=0.01 | dphi max | rms [2a] | pairs | d broken | d bonds(100) |")
    md.append("|---|---|---|---|---|---|---|---|---|")
    for p in perturbed:
        md.append("| %s | %s | %s | %.1e | %.3f | %.2f | %.2f | %+d | %+d |" % (
            p["name"], p["twin"], p["eps"], p["dphi_first"], p["dphi_max"], p["rms"], p["pairs"], p["dbroken"],
            p["dbonds_final"]))
    md.append("")
    md.append("## The explicit stepper's stop rule and the residual it leaves\n")
    md.append("alpha_max = 1 / (12 (k_c + k n_t l_a / 4a)) = %.4g / k (k_c = %.3g k). While alpha = alpha_max, "
              "the rule (largest and mean move < d for 20 steps) fires when every force is below d / alpha_max, "
              "a relative residual d / (alpha_max pi a^2 P) = %.0f d / (P/P_o): the rule is a force tolerance "
              "that loosens as 1/P. Rotations do not count in the rule. `over rule`: pressures whose force "
              "residual exceeds twice that bound (moves kept small by the hard limit, not by small forces).\n"
              % (alpha_max, k_c, 1 / (alpha_max * load_unit)))
    md.append("| setting | rule bound at P=0.01 / 1 / 100 | res worst | res median | force worst | torque worst | "
              "over rule | cap hits | steps |")
    md.append("|---|---|---|---|---|---|---|---|---|")
    for r in results:
        if r.get("solver") == "explicit" and "cpu_median_s" in r:
            d = float(r["value"])
            b = [d / (alpha_max * load_unit * p) for p in (0.01, 1.0, 100.0)]
            md.append("| %s | %.2g / %.2g / %.2g | %.1e | %.1e | %.1e | %.1e | %d | %d | %d |" % (
                r["name"], b[0], b[1], b[2], r["res_worst"], r["res_median"], r["force_rel_worst"],
                r["torque_rel_worst"], r["steps_over_rule"], r["cap_hits"], r["iterations"]))
    md.append("")
    for r in results:
        if r.get("group") == "diagnostic" and "cpu_median_s" in r:
            md.append("\nDiagnostic `%s` (core.hard_limit = false, not the sweep's model): res worst %.1e, median %.1e, "
                      "%d pressures over the rule's bound, largest overlap %.3g [2a] (%.0f x a/10), largest phi %.3g, "
                      "smallest height %.3g [2a], CPU %.2f s.\n" % (
                          r["name"], r["res_worst"], r["res_median"], r["steps_over_rule"], r["max_overlap"],
                          r["max_overlap"] / DELTA_MAX, r["phi_max"], r["height_min"], r["cpu_median_s"]))
    md.append("Per pressure (explicit): relative residual / steps / largest overlap [a/10]:\n")
    ex = [n for n in per_step if byname[n].get("group") == "sweep" and n.startswith("explicit_")]
    md.append("| P/P_o | " + " | ".join(ex) + " |")
    md.append("|---" * (len(ex) + 1) + "|")
    for k, p in enumerate(pressure):
        md.append("| %.3g | " % p + " | ".join("%.1e / %d / %.4f" % (per_step[n]["residual"][k], per_step[n]["iterations"][k],
                                                                       per_step[n]["max_overlap"][k] / DELTA_MAX)
                                                for n in ex) + " |")
    md.append("")
    md.append("phi(P) per setting (seed 1):\n")
    names = [n for n in per_step if byname[n]["group"] == "sweep"]
    md.append("| P/P_o | " + " | ".join(names) + " |")
    md.append("|---" * (len(names) + 1) + "|")
    for k, p in enumerate(pressure):
        md.append("| %.3g | " % p + " | ".join("%.4f" % per_step[n]["phi"][k] for n in names) + " |")
    md.append("")
    open(os.path.join(HERE, "results.md"), "w").write("\n".join(md))
    print("\n".join(md[:len(results) + 40]))


if __name__ == "__main__":
    main()
