#!/usr/bin/python3
"""Stability at the extremes (issue 4 item 9): classify every run of run.sh.

Reads out/runs.tsv, out/<case>__<solver>.{h5,log,err} and out/bad_inputs.tsv; writes
  results.csv   one row per case and solver: outcome class, step counts, worst residual, checks, CPU, message;
                then one row per bad input (case bad:<name>, outcome refused or CHECK)
  results.md    the tables quoted in README.md (outcome grid, per-run rows, bad inputs, total time)

Per step of /steps (termination: 0 converged, 1 iteration cap, 2 stalled, 3 failure):
  ok           termination 0, settled 1, residual_relative <= tolerance
  floor        termination 0, settled 1, tolerance < residual_relative <= residual_floor (Newton's
               round-off floor when its trust region collapses)
  near         termination 0, residual_relative within 10 x max(tolerance, residual_floor): not
               flagged, but above what was asked
  FALSE        termination 0 and residual_relative > 10 x max(tolerance, residual_floor): a false
               convergence. For the explicit stepper termination 0 means that the paper's
               displacement rule fired (documented as not a force criterion); it is reported as
               class "stop rule" but counted as a false convergence by the definition of the brief
  passes       termination 0 but not settled: the bond passes did not settle within solver.max_passes
  cap / stalled / failure   termination 1 / 2 / 3
A run's outcome is its worst step, in the order
  NaN > crash > hang > FALSE > inconsistent > stop rule > failure > stalled > cap > passes > near > floor > ok
plus 'crash' (exit code not 0, output missing or short), 'hang' (killed by the time limit), 'NaN' (any
non-finite number in /steps, a position, an orientation, a wall or the box).

Consistency checks of the file's own columns (nothing recomputed that the file does not fix):
  max_overlap <= a/10 = 0.05 [2a]; phi in (0, 1); phi = N (pi/6) / (Lx Ly H) with H the wall gap
  (piston), L_z (bulk) or max z - min z + 1 (slab) of the snapshot written after the step;
  residual_relative >= force_max / (pi a^2 P) = force_max / (P/P_o l_o) (the relative residual is a
  max over terms, the force term among them); settled => termination 0; certified => termination 0;
  enthalpy = energy_bonds + energy_core + energy_walls + energy_load; iterations >= 0, passes >= 1,
  bonds_broken >= 0, cpu_seconds >= 0; the pressures are the protocol's, one row each, and
  snapshots = rows + 1.
"""
import csv
import math
import os
import re
import sys

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "out")
HARD_LIMIT = 0.05   # a/10 in units of 2a
L_O = 0.5           # default l_o [2a]: pi a^2 P = (P/P_o) k l_o

SEVERITY = ["ok", "floor", "near", "passes", "cap", "stalled", "failure", "stop rule", "inconsistent", "FALSE",
            "hang", "crash", "NaN"]
SOLVERS = ["newton", "lbfgs", "explicit", "explicit_tight"]


def worst(classes):
    return max(classes, key=SEVERITY.index) if classes else "crash"


def scene_value(toml, key, default=None):
    """A key of the stored scene TOML (flat parse, enough for numbers and strings)."""
    section, name = key.split(".") if "." in key else ("", key)
    cur = ""
    for line in toml.splitlines():
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        if line.startswith("["):
            cur = line.strip("[]")
        elif cur == section and "=" in line and line.split("=", 1)[0].strip() == name:
            v = line.split("=", 1)[1].strip().strip('"')
            try:
                return float(v)
            except ValueError:
                return v
    return default


def protocol(toml):
    p1 = scene_value(toml, "pressure.P_1")
    pmax = scene_value(toml, "pressure.P_max")
    if scene_value(toml, "pressure.protocol") == "linear":
        step = scene_value(toml, "pressure.step")
        n = int(math.floor((pmax - p1) / step * (1 + 1e-12))) + 1
        return [p1 + k * step for k in range(n)]
    r = scene_value(toml, "pressure.ratio")
    n = int(math.floor(math.log(pmax / p1) / math.log(r) * (1 + 1e-12) + 1e-9)) + 1
    return [p1 * r**k for k in range(n)]


def log_messages(path):
    """step -> the '! message' of its table row on stdout."""
    out = {}
    if not os.path.exists(path):
        return out
    for line in open(path, errors="replace"):
        m = re.match(r"\s*(\d+)\s+\S+.*?  ! (.*)$", line.rstrip("\n"))
        if m:
            out[int(m.group(1))] = m.group(2)
    return out


def check_file(path):
    """Returns (steps dict, per-step info, list of consistency problems, non-finite description or '')."""
    problems = []
    nonfinite = ""
    with h5py.File(path, "r") as f:
        toml = f.attrs["scene"]
        toml = toml.decode() if isinstance(toml, bytes) else toml
        st = {k: f["steps"][k][...] for k in f["steps"]}
        rows = int(f["steps"].attrs["rows"])
        nsnap = int(f["snapshots"].attrs["count"])
        snaps = []
        for k in range(nsnap):
            g = f[f"snapshots/{k}"]
            snap = {a: g.attrs[a] for a in g.attrs}
            snap["position"] = g["position"][...]
            snap["orientation"] = g["orientation"][...]
            snaps.append(snap)
    for name, col in st.items():
        if not np.all(np.isfinite(col)):
            bad = np.where(~np.isfinite(col))[0]
            nonfinite = nonfinite or f"/steps/{name} row {bad[0]} = {col[bad[0]]}"
    for k, s in enumerate(snaps):
        for what in ("position", "orientation"):
            if not np.all(np.isfinite(s[what])):
                nonfinite = nonfinite or f"/snapshots/{k}/{what}"
        for what in ("box", "wall_bottom", "wall_top"):
            if not np.all(np.isfinite(np.asarray(s[what], dtype=float))):
                nonfinite = nonfinite or f"/snapshots/{k} {what}"
    if nsnap != rows + 1:
        problems.append(f"{nsnap} snapshots for {rows} rows")
    tol = scene_value(toml, "solver.tolerance", 1e-10)
    model = scene_value(toml, "loading.model", "piston")
    expected = protocol(toml)
    if rows != len(expected):
        problems.append(f"{rows} rows, protocol has {len(expected)} pressures")
    n = min(rows, len(expected))
    if n and not np.allclose(st["pressure"][:n], expected[:n], rtol=1e-9, atol=0):
        problems.append("pressures differ from the protocol")
    for k in range(rows):
        g = lambda c: float(st[c][k])
        where = f"step {k} (P/P_o={g('pressure'):.3g})"
        if g("max_overlap") > HARD_LIMIT * (1 + 1e-9):
            problems.append(f"{where}: max_overlap {g('max_overlap'):.17g} > a/10")
        if not 0 < g("phi") < 1:
            problems.append(f"{where}: phi = {g('phi')}")
        if g("settled") == 1 and g("termination") != 0:
            problems.append(f"{where}: settled with termination {g('termination'):.0f}")
        if g("certified") == 1 and g("termination") != 0:
            problems.append(f"{where}: certified with termination {g('termination'):.0f}")
        load = g("pressure") * L_O
        if g("residual_relative") < g("force_max") / load * (1 - 1e-9):
            problems.append(f"{where}: residual_relative {g('residual_relative'):.3g} < force_max / (pi a^2 P) "
                            f"{g('force_max') / load:.3g}")
        terms = [g(c) for c in ("energy_bonds", "energy_core", "energy_walls", "energy_load")]
        scale = max(abs(t) for t in terms + [g("enthalpy")]) or 1.0
        if abs(sum(terms) - g("enthalpy")) > 1e-9 * scale:
            problems.append(f"{where}: enthalpy {g('enthalpy'):.10g} != sum of terms {sum(terms):.10g}")
        if g("iterations") < 0 or g("passes") < 1 or g("bonds_broken") < 0 or g("cpu_seconds") < 0:
            problems.append(f"{where}: negative count or time")
        if k + 1 < len(snaps):
            s = snaps[k + 1]
            N = s["position"].shape[0]
            box = np.asarray(s["box"], dtype=float)
            if model == "bulk":
                H = box[2]
            elif model == "piston":
                H = float(s["wall_top"]) - float(s["wall_bottom"])
            else:
                z = s["position"][:, 2]
                H = z.max() - z.min() + 1.0
            phi = N * math.pi / 6 / (box[0] * box[1] * H)
            if abs(phi - g("phi")) > 1e-9 * phi:
                problems.append(f"{where}: phi {g('phi'):.10g}, snapshot gives {phi:.10g}")
    return st, toml, problems, nonfinite


def classify_steps(st, tol, explicit):
    out = []
    for k in range(len(st["termination"])):
        term = int(st["termination"][k]) if np.isfinite(st["termination"][k]) else -1
        res = float(st["residual_relative"][k])
        floor = float(st["residual_floor"][k]) if np.isfinite(st["residual_floor"][k]) else 0.0
        bound = max(tol, floor)
        if not np.isfinite(res):
            c = "NaN"
        elif term == 0:
            if res > 10 * bound:
                c = "stop rule" if explicit else "FALSE"
            elif st["settled"][k] != 1:
                c = "passes"
            elif res <= tol:
                c = "ok"
            elif res <= floor:
                c = "floor"
            else:
                c = "near"
        else:
            c = {1: "cap", 2: "stalled", 3: "failure"}.get(term, "NaN")
        out.append(c)
    return out


def excerpt(text, n=110):
    text = " ".join(text.split())
    return text if len(text) <= n else text[: n - 3] + "..."


def main():
    runs = list(csv.DictReader(open(os.path.join(OUT, "runs.tsv")), delimiter="\t"))
    if not runs:
        sys.exit("no runs in out/runs.tsv: run run.sh first")
    results = []
    for r in runs:
        case, solver, rc = r["case"], r["solver"], int(r["exit"])
        base = os.path.join(OUT, f"{case}__{solver}")
        err = open(base + ".err", errors="replace").read().strip() if os.path.exists(base + ".err") else ""
        msgs = log_messages(base + ".log")
        row = dict(case=case, solver=solver, exit=rc, cpu_s=float(r["cpu_s"]), wall_s=float(r["wall_s"]),
                   outcome="", steps="", steps_ok=0, steps_total=0, worst_residual=float("nan"),
                   max_overlap=float("nan"), phi_last=float("nan"), explicit_cap_hits=0, problems="",
                   message="", command=r["command"])
        classes = []
        st = None
        if os.path.exists(base + ".h5"):
            try:
                st, toml, problems, nonfinite = check_file(base + ".h5")
            except Exception as e:  # an unreadable file is itself a finding
                problems, nonfinite, st = [f"cannot read {base}.h5: {e}"], "", None
        else:
            problems, nonfinite = ["no output file"], ""
        if st is not None and len(st.get("termination", [])):
            tol = scene_value(toml, "solver.tolerance", 1e-10)
            explicit = scene_value(toml, "solver.kind") == "explicit"
            classes = classify_steps(st, tol, explicit)
            row["steps_total"] = len(classes)
            row["steps_ok"] = sum(c in ("ok", "floor", "near") for c in classes)
            row["steps"] = " ".join(classes)
            row["worst_residual"] = float(np.nanmax(st["residual_relative"]))
            row["max_overlap"] = float(np.nanmax(st["max_overlap"]))
            row["phi_last"] = float(st["phi"][-1])
            if explicit:
                cap = int(scene_value(toml, "solver.explicit_max_steps", 1000000))
                row["explicit_cap_hits"] = int(np.sum(st["iterations"] >= cap))
        if nonfinite:
            classes.append("NaN")
            problems.append("non-finite: " + nonfinite)
        if rc in (124, 137, 143):
            classes.append("hang")
        elif rc not in (0, 3):  # 3: finished, with unsettled steps (classified from /steps below)
            classes.append("crash")
        elif st is None:
            classes.append("crash")
        if problems and not nonfinite and rc in (0, 3):
            classes.append("inconsistent")
        row["outcome"] = worst(classes)
        row["problems"] = "; ".join(problems)
        # the message: stderr for a crash, else the first step's '!' message, else the stop rule
        if rc not in (0, 3) and err:
            row["message"] = excerpt(err.splitlines()[-1])
        elif msgs:
            k = min(msgs)
            distinct = len(set(re.sub(r"[-+0-9.e]+", "#", m) for m in msgs.values()))
            row["message"] = excerpt(f"step {k}: {msgs[k]}" + (f" (+{len(msgs) - 1} more)" if len(msgs) > 1 else ""))
        elif "stop rule" in classes:
            row["message"] = "displacement rule fired at every step; residual left is reported"
        results.append(row)

    bad = list(csv.DictReader(open(os.path.join(OUT, "bad_inputs.tsv")), delimiter="\t"))
    for b in bad:
        err = b["stderr"].strip()
        # the message after "oedo: error: " (and after a "--set: " or "file:line: " prefix)
        body = err.split("error:", 1)[-1]
        names_key = b["key"] in body
        names_val = re.search(r"=\s*" + re.escape(b["value"]) + r"(?![0-9.e])", body) is not None
        gives_range = bool(re.search(r"must be|allowed", body))
        b["verdict"] = "ok" if (b["exit"] == "2" and b["stderr_lines"] == "1" and not b["files_left"].strip()
                                and names_key and names_val and gives_range) else "CHECK"
        b["checks"] = (f"exit {b['exit']}, {b['stderr_lines']} line(s), key {'yes' if names_key else 'NO'}, "
                       f"value {'yes' if names_val else 'NO'}, range {'yes' if gives_range else 'NO'}, "
                       f"files left: {b['files_left'].strip() or 'none'}")

    fields = ["case", "solver", "outcome", "steps_ok", "steps_total", "steps", "worst_residual", "max_overlap",
              "phi_last", "explicit_cap_hits", "exit", "cpu_s", "wall_s", "message", "problems", "command"]
    with open(os.path.join(HERE, "results.csv"), "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=fields)
        w.writeheader()
        for row in results:
            w.writerow({k: (f"{row[k]:.4g}" if isinstance(row[k], float) else row[k]) for k in fields})
        for b in bad:  # the refused inputs, one row each
            w.writerow(dict(case="bad:" + b["name"], solver="(input)", outcome="refused" if b["verdict"] == "ok"
                            else "CHECK", exit=b["exit"], message=b["stderr"].strip().replace(OUT + "/", "out/"),
                            problems="" if b["verdict"] == "ok" else b["checks"],
                            command="oedo run -q " + b["args"].replace(OUT + "/", "out/")))

    total = open(os.path.join(OUT, "total.txt")).read().strip() if os.path.exists(os.path.join(OUT, "total.txt")) else ""
    cases = list(dict.fromkeys(r["case"] for r in results))
    by = {(r["case"], r["solver"]): r for r in results}
    md = ["# Stability at the extremes: results", "",
          "Written by `analyse.py` from `out/` (run `run.sh` first). Outcome = the worst step of a run "
          "(see analyse.py); `steps` counts steps that converged (ok, at Newton's round-off floor, or within 10x "
          "of the tolerance) out of all steps.", ""]
    if total:
        md += ["Time: " + total.replace("\n", "; ") + ".", ""]
    md += ["## Outcome grid", "", "| case | " + " | ".join(SOLVERS) + " |", "|---|" + "---|" * len(SOLVERS)]
    for c in cases:
        cells = []
        for s in SOLVERS:
            r = by.get((c, s))
            cells.append("" if r is None else f"{r['outcome']} ({r['steps_ok']}/{r['steps_total']})")
        md.append(f"| {c} | " + " | ".join(cells) + " |")
    md += ["", "## Every run", "",
           "| case | solver | outcome | steps | worst residual | max overlap | phi last | cpu s | exit | message |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        cap = f" (cap hit at {r['explicit_cap_hits']} steps)" if r["explicit_cap_hits"] else ""
        md.append(f"| {r['case']} | {r['solver']} | {r['outcome']} | {r['steps_ok']}/{r['steps_total']} | "
                  f"{r['worst_residual']:.2e} | {r['max_overlap']:.4g} | {r['phi_last']:.4f} | {r['cpu_s']:.2f} | "
                  f"{r['exit']} | {(r['message'] + cap).replace('|', '/')} |")
    incons = [r for r in results if r["problems"] and r["outcome"] not in ("crash",)]
    md += ["", "## Consistency problems", ""]
    if incons:
        for r in incons:
            md.append(f"- {r['case']} / {r['solver']}: {excerpt(r['problems'], 400)}")
    else:
        md.append("None: every file passed the checks listed in analyse.py.")
    md += ["", "## Bad inputs (must exit 2, one line naming key, value and range, no file)", "",
           "| name | arguments | expected key = value | verdict | checks | stderr |", "|---|---|---|---|---|---|"]
    for b in bad:
        args = b["args"].replace(OUT + "/", "out/")
        md.append(f"| {b['name']} | `{args}` | {b['key']} = {b['value']} | {b['verdict']} | {b['checks']} | "
                  f"{b['stderr'].strip().replace('|', '/').replace(OUT + '/', 'out/')} |")
    open(os.path.join(HERE, "results.md"), "w").write("\n".join(md) + "\n")

    counts = {}
    for r in results:
        counts[r["outcome"]] = counts.get(r["outcome"], 0) + 1
    print("outcomes:", ", ".join(f"{k} {v}" for k, v in sorted(counts.items(), key=lambda kv: SEVERITY.index(kv[0]))))
    print("bad inputs:", sum(b["verdict"] == "ok" for b in bad), "of", len(bad), "refused as required")
    print("wrote results.csv, results.md")


if __name__ == "__main__":
    main()
