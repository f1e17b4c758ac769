#!/usr/bin/env python3
"""Peer benchmark, oedo against LAMMPS: frictionless spheres with a one-sided harmonic repulsion
in a fixed cubic periodic box, minimized from a random start to a force 2-norm below 1e-12.

Usually run through run_peer.sh. Usage:
    peer.py [--n N ...] [--phi PHI ...] [--seeds S ...] [--timeout SECONDS] [--work DIR]
            [--lammps CONFIG,...] [--oedo KIND,...] [--results FILE]

Every minimizer's path from a start near jamming is chaotic: one ulp of oedo's tolerance (which
scales L-BFGS's variables) took N = 4000, phi = 0.645, seed 1 from 9018 to 26149 iterations, and
FIRE's count jumps with its timestep. So with several --seeds (one random start each) the summary
compares medians over the starts, and the ratio is that of the medians.

Environment: OEDO (oedo binary, default build/oedo of the repository), LMP (LAMMPS binary,
default lmp). Every run is serial and gets OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1; runs are
done one after another. Work files (starts, logs, dumps, HDF5) go under --work (default a new
/tmp/oedo-peer.* directory), never into the repository.
"""
import argparse
import datetime
import json
import math
import os
import platform
import re
import resource
import shlex
import signal
import statistics
import subprocess
import sys
import time

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.dont_write_bytecode = True  # no __pycache__ in the repository
sys.path.insert(0, HERE)
import analyze  # noqa: E402

FTOL = 1e-12  # the force 2-norm both codes must reach [k d]

# LAMMPS minimizer settings. name -> (min_style, timestep, min_modify arguments, pair law).
# "exact" is nm/cut (n=-1, m=-2), exactly the harmonic law (see check_law.sh); "table" is a fine
# spline table of the same law: faster per force evaluation but not exact, so it is reported as a
# reference and never counted as LAMMPS's best. The timesteps are what a scan on N = 1000 found
# best (README.md); the FIRE timestep also sets FIRE's largest step, tmax * dt = 10 dt. FIRE's
# iteration count jumps erratically with dt, so three timesteps are run and the best one counts.
LAMMPS_CONFIGS = {
    "fire-verlet": ("fire", 0.05, "integrator verlet", "exact"),
    "fire-verlet-dt0.03": ("fire", 0.03, "integrator verlet", "exact"),
    "fire-verlet-dt0.06": ("fire", 0.06, "integrator verlet", "exact"),
    "fire": ("fire", 0.03, "integrator eulerimplicit", "exact"),
    "cg": ("cg", 0.005, "line quadratic", "exact"),
    "cg-forcezero": ("cg", 0.005, "line forcezero", "exact"),
    "fire-verlet-table": ("fire", 0.05, "integrator verlet", "table"),
}
DEFAULT_LAMMPS = "fire-verlet,fire-verlet-dt0.03,fire-verlet-dt0.06,fire,cg,cg-forcezero,fire-verlet-table"
# oedo settings by row name: the solver, and what else it sets. "lbfgs-newton" is L-BFGS down to a
# relative residual of 1e-6, then Newton to the target (which certifies the minimum): a random
# start's relative residual is O(1) here, below the default threshold of the approach (100), so it
# is asked for explicitly, with no budget.
# L-BFGS stops on the spheres' rms force (solver.residual_norm = rms, since session 25), which at
# solver.tolerance = 1e-12 / sqrt(N) is LAMMPS's own test, |F|_2 <= 1e-12; Newton has only the
# largest sphere's force, for which that tolerance guarantees the 2-norm and asks for more.
RMS = {"solver.residual_norm": "rms"}
OEDO_KINDS = {
    "newton": {"solver.kind": "newton"},
    "lbfgs": {"solver.kind": "lbfgs", **RMS},
    # Five correction pairs instead of ten: oedo's counterpart of LAMMPS's second timestep. Over ten
    # starts at N = 4000 the faster at both densities (session 21, then with NLopt).
    "lbfgs-m5": {"solver.kind": "lbfgs", "solver.lbfgs_memory": "5", **RMS},
    # The stop of sessions 20-24: the largest sphere's force (max |F_i| <= 1e-12 / sqrt(N)), which
    # at N = 16000 sits at the round-off of the forces (bench/peer/README.md, session 24).
    "lbfgs-m5-maxnorm": {"solver.kind": "lbfgs", "solver.lbfgs_memory": "5"},
    # On LBFGSpp, the default library of sessions 22-23 (oedo's own driver, the same algorithm, since
    # session 24).
    "lbfgs-lbfgspp": {"solver.kind": "lbfgs", "solver.lbfgs_library": "lbfgspp", **RMS},
    "lbfgs-lbfgspp-m5": {"solver.kind": "lbfgs", "solver.lbfgs_library": "lbfgspp", "solver.lbfgs_memory": "5",
                         **RMS},
    # L-BFGS driven by NLopt, the default before session 22 (LBFGSpp since).
    "lbfgs-nlopt": {"solver.kind": "lbfgs", "solver.lbfgs_library": "nlopt", **RMS},
    "lbfgs-nlopt-m5": {"solver.kind": "lbfgs", "solver.lbfgs_library": "nlopt", "solver.lbfgs_memory": "5", **RMS},
    "lbfgs-pre": {"solver.kind": "lbfgs", "solver.lbfgs_precondition_every": "100", **RMS},
    "lbfgs-newton": {"solver.kind": "newton", "solver.lbfgs_approach": "1e-6", "solver.lbfgs_approach_from": "0",
                     "solver.lbfgs_approach_budget": "1e6", "solver.lbfgs_approach_precondition_every": "0"},
}

LAMMPS_INPUT = """\
# oedo peer benchmark: {name}
units lj
atom_style atomic
atom_modify map array
boundary p p p
read_data {data}
{pair}
neighbor 0.3 bin
neigh_modify every 1 delay 0 check yes
thermo_style custom step pe fnorm fmax
thermo_modify norm no format float %.17g
thermo 1000
timestep {dt}
min_style {style}
min_modify {modify}
minimize 0.0 {ftol:.17g} 1000000 10000000
write_dump all custom {dump} id x y z modify sort id format float %.17g
"""
PAIR_EXACT = """\
# E = E0/(n-m) [m (r0/r)^n - n (r0/r)^m] with n=-1, m=-2, r0=1, E0=1/2, cut 1, shifted:
# E = (1/2)(1 - r)^2 for r < 1 (check_law.sh)
pair_style nm/cut 1.0
pair_coeff 1 1 0.5 1.0 -1 -2 1.0
pair_modify shift yes"""
PAIR_TABLE = """\
pair_style table spline 100000
pair_coeff 1 1 {table} HARM 1.0"""


def env_threads():
    env = dict(os.environ)
    env["OMP_NUM_THREADS"] = "1"
    env["OPENBLAS_NUM_THREADS"] = "1"
    return env


def run_timed(cmd, timeout, log_path, cwd=None):
    """Run cmd (list); returns (returncode or None on timeout, wall s, child cpu s)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    with open(log_path, "w") as log:
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, cwd=cwd, env=env_threads(),
                                start_new_session=True)
        try:
            rc = proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
            rc = None
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return rc, wall, cpu


def write_table(path):
    n, lo, hi = 20001, 0.001, 1.0
    r = np.linspace(lo, hi, n)
    with open(path, "w") as f:
        f.write(f"# one-sided harmonic E = (1 - r)^2 / 2, F = 1 - r\nHARM\nN {n} R {lo:.17g} {hi:.17g}\n\n")
        for i, x in enumerate(r, start=1):
            f.write(f"{i} {x:.17g} {0.5 * (1 - x) ** 2:.17g} {1 - x:.17g}\n")


def run_lammps(lmp, name, data, work, tag, timeout):
    style, dt, modify, law = LAMMPS_CONFIGS[name]
    table = os.path.join(work, "harmonic.table")
    if law == "table" and not os.path.exists(table):
        write_table(table)
    pair = PAIR_EXACT if law == "exact" else PAIR_TABLE.format(table=table)
    dump = os.path.join(work, f"{tag}.dump")
    inp = os.path.join(work, f"{tag}.in")
    logf = os.path.join(work, f"{tag}.log")
    for stale in (dump, logf):
        if os.path.exists(stale):
            os.remove(stale)
    with open(inp, "w") as f:
        f.write(LAMMPS_INPUT.format(name=name, data=data, pair=pair, dt=dt, style=style, modify=modify,
                                    ftol=FTOL, dump=dump))
    cmd = [lmp, "-in", inp, "-log", logf, "-screen", "none", "-nocite"]
    rc, wall, cpu = run_timed(cmd, timeout, os.path.join(work, f"{tag}.out"), cwd=work)
    row = {"code": f"lammps {name}", "exact": law == "exact", "wall": wall, "cpu": cpu,
           "setting": f"min_style {style}; timestep {dt}; min_modify {modify}; pair {'nm/cut' if law == 'exact' else 'table spline 100000'}"}
    text = open(logf).read() if os.path.exists(logf) else ""
    if rc is None:
        row["status"] = f"timeout {timeout:g} s"
        return row
    if rc != 0 or "Minimization stats" not in text:
        err = re.findall(r"^ERROR.*$", text, re.M)
        row["status"] = "failed: " + (err[-1] if err else f"exit {rc}")
        return row
    m = re.search(r"Stopping criterion = (.*)", text)
    row["stop"] = m.group(1).strip()
    m = re.search(r"Energy initial, next-to-last, final =\s*\n\s*(\S+)\s+(\S+)\s+(\S+)", text)
    row["energy_code"] = float(m.group(3))
    m = re.search(r"Force two-norm initial, final = (\S+) (\S+)", text)
    row["fnorm_code"] = float(m.group(2))
    m = re.search(r"Iterations, force evaluations = (\d+) (\d+)", text)
    row["iterations"], row["evaluations"] = int(m.group(1)), int(m.group(2))
    m = re.search(r"Loop time of (\S+) on", text)
    row["solver_wall"] = float(m.group(1))
    # LAMMPS times the loop by the wall clock; its "% CPU use" line turns that into CPU time, which
    # is what oedo's cpu_seconds measures (and what a loaded machine leaves comparable).
    m = re.search(r"([0-9.]+)% CPU use with", text)
    row["solver"] = row["solver_wall"] * (float(m.group(1)) / 100.0 if m else 1.0)
    row["converged"] = row["stop"] == "force tolerance"
    row["status"] = "converged" if row["converged"] else f"stopped: {row['stop']}"
    if os.path.exists(dump):
        row.update(measured(analyze.measure_file(dump)))
    return row


def run_oedo(oedo, kind, start_txt, box, n, work, tag, timeout):
    out = os.path.join(work, f"{tag}.h5")
    if os.path.exists(out):
        os.remove(out)
    # oedo stops on the per-sphere forces' rms (or their largest) <= tol * pi a^2 P, and pi a^2 P = 1
    # here (P = 2 P_o, P_o = k l_o / (pi a^2), l_o = 1/2); |F|_2 = sqrt(N) rms <= sqrt(N) max |F_i|,
    # so this tolerance is the 2-norm target (or guarantees it).
    tol = FTOL / math.sqrt(n)
    norm = "rms |F_i|, i.e. |F|_2 <= 1e-12" if OEDO_KINDS[kind].get("solver.residual_norm") == "rms" else "max |F_i|"
    sets = {
        "initial.kind": "file", "initial.file": start_txt, "loading.model": "bulk", "loading.box": "fixed",
        "box.Lx": f"{box:.17g}", "box.Ly": f"{box:.17g}", "box.Lz": f"{box:.17g}", "bonds.mode": "none", "system.n_t": "0",
        "core.hard_limit": "false", "core.k_c": "1", "pressure.P_1": "2", "pressure.P_max": "2",
        "solver.tolerance": f"{tol:.17g}", **OEDO_KINDS[kind],
    }
    cmd = [oedo, "run", "-q"]
    for k, v in sets.items():
        cmd += ["--set", f"{k}={v}"]
    cmd += ["-o", out]
    rc, wall, cpu = run_timed(cmd, timeout, os.path.join(work, f"{tag}.out"))
    row = {"code": f"oedo {kind}", "exact": True, "wall": wall, "cpu": cpu,
           "setting": ", ".join(f"{k}={v}" for k, v in OEDO_KINDS[kind].items()) + f", solver.tolerance={tol:.3g} ({norm})"}
    if rc is None:
        row["status"] = f"timeout {timeout:g} s"
        return row
    if rc != 0 or not os.path.exists(out):
        tail = open(os.path.join(work, f"{tag}.out")).read().strip().splitlines()[-1:]
        row["status"] = f"failed (exit {rc}): " + (tail[0] if tail else "")
        return row
    with h5py.File(out, "r") as f:
        s = f["steps"]
        col = {k: float(s[k][-1]) for k in s}
    row["iterations"] = int(col["iterations"])
    row["solver"] = col["cpu_seconds"]
    row["solver_wall"] = col["wall_seconds"]
    row["energy_code"] = col["energy_core"] * 0.125  # E_o = k l_o^2 / 2 = k d^2 / 8
    row["fnorm_code"] = col["force_rms"] * math.sqrt(n)
    term = int(col["termination"])
    row["converged"] = term == 0 and col["settled"] == 1.0
    row["status"] = "converged" if row["converged"] else \
        f"termination {term} ({['converged', 'iteration cap', 'stalled', 'failure'][term] if 0 <= term < 4 else '?'})"
    row.update(measured(analyze.measure_file(out)))
    return row


def measured(m):
    return {"energy": m["energy"], "epp": m["energy_per_particle"], "fnorm": m["force_2norm"],
            "fmax": m["force_max"], "contacts": m["contacts"]}


def make_starts(n, phi, seed, work):
    prefix = os.path.join(work, f"start_N{n}_phi{phi:g}_s{seed}")
    out = subprocess.run([sys.executable, os.path.join(HERE, "make_start.py"), str(n), repr(phi), str(seed), prefix],
                         check=True, capture_output=True, text=True).stdout
    return prefix, float(out.split()[0])


def fmt(v, spec, missing="-"):
    return missing if v is None else format(v, spec)


HEADER = ["N", "phi", "seed", "code / minimizer", "status", "iter", "f-evals", "E/N [k d^2]", "|F|_2 [k d]",
          "solver cpu s", "solver wall s", "wall s", "cpu s", "solver cpu / oedo-newton", "wall / oedo-newton"]


def table_rows(rows):
    out = []
    for r in rows:
        ref = r.get("ref") or {}
        ratio = r.get("solver") / ref["solver"] if r.get("solver") and ref.get("solver") else None
        wratio = r["wall"] / ref["wall"] if ref.get("wall") and r.get("solver") else None
        code = r["code"] + ("" if r["exact"] else " (inexact law)")
        out.append([str(r["N"]), f"{r['phi']:g}", str(r["seed"]), code, r["status"], fmt(r.get("iterations"), "d"),
                    fmt(r.get("evaluations"), "d"), fmt(r.get("epp"), ".10e"), fmt(r.get("fnorm"), ".2e"),
                    fmt(r.get("solver"), ".3f"), fmt(r.get("solver_wall"), ".3f"), fmt(r["wall"], ".3f"),
                    fmt(r["cpu"], ".3f"),
                    fmt(ratio, ".3f"), fmt(wratio, ".3f")])
    return out


def print_text(rows, file=sys.stdout):
    body = table_rows(rows)
    widths = [max(len(h), *(len(b[i]) for b in body)) if body else len(h) for i, h in enumerate(HEADER)]
    print("  ".join(h.rjust(w) if i not in (3, 4) else h.ljust(w) for i, (h, w) in enumerate(zip(HEADER, widths))),
          file=file)
    for b in body:
        print("  ".join(c.rjust(w) if i not in (3, 4) else c.ljust(w) for i, (c, w) in enumerate(zip(b, widths))),
              file=file)


def describe(speedup):
    return f"oedo {speedup:.3g}x faster" if speedup >= 1 else f"oedo {1 / speedup:.3g}x slower"


def per_code(rows):
    """The rows of one case grouped by minimizer, each group in seed order."""
    out = {}
    for r in sorted(rows, key=lambda r: r["seed"]):
        out.setdefault(r["code"], []).append(r)
    return out


def complete(group, seeds):
    """Converged from every start of the case: only such a minimizer has a median to compare."""
    return len(group) == len(seeds) and all(r.get("converged") for r in group)


def medians_table(cases):
    """Per case and minimizer: starts converged, median iterations and solver CPU, and its range."""
    out = []
    for (n, phi), rows in cases.items():
        seeds = sorted({r["seed"] for r in rows})
        for code, group in per_code(rows).items():
            done = [r for r in group if r.get("converged")]
            cpu = [r["solver"] for r in done]
            its = [r["iterations"] for r in done]
            out.append([str(n), f"{phi:g}", code, f"{len(done)} of {len(seeds)}",
                        fmt(statistics.median(its) if its else None, ".0f"), fmt(statistics.median(cpu) if cpu else None, ".3f"),
                        f"{min(cpu):.3f}-{max(cpu):.3f}" if cpu else "-"])
    return out


MEDIANS_HEADER = ["N", "phi", "code / minimizer", "converged", "median iter", "median solver cpu s",
                  "solver cpu s, range"]


def summaries(cases):
    """Per case: oedo newton, oedo lbfgs and oedo's fastest row against LAMMPS's best exact minimizer,
    by the median solver CPU over the case's starts (seeds). A minimizer takes part only if it
    converged from every start; LAMMPS's best is the one with the smallest median."""
    lines = []
    if any(len({r["seed"] for r in rows}) == 1 for rows in cases.values()):
        lines.append("one start per case: each ratio below is one draw of a chaotic path (--seeds 1 2 3 4 5 for medians)")
    for (n, phi), rows in cases.items():
        seeds = sorted({r["seed"] for r in rows})
        groups = per_code(rows)
        med = {c: statistics.median([r["solver"] for r in g]) for c, g in groups.items() if complete(g, seeds)}
        medw = {c: statistics.median([r["wall"] for r in g]) for c, g in groups.items() if complete(g, seeds)}
        over = f"median solver CPU over {len(seeds)} starts" if len(seeds) > 1 else f"solver CPU, seed {seeds[0]}"
        # issue 5's targets, set for N = 4000: oedo >= 5x LAMMPS's best at phi = 0.645, >= 3x at 0.70
        target = None if n != 4000 else 5.0 if abs(phi - 0.645) < 1e-9 else 3.0 if abs(phi - 0.70) < 1e-9 else None
        lam = [c for c in med if c.startswith("lammps") and groups[c][0]["exact"]]
        if not lam:
            lines.append(f"N={n} phi={phi:g}: no LAMMPS minimizer reached |F|_2 < {FTOL:g} from every start")
            continue
        best = min(lam, key=med.get)
        bestw = min(lam, key=medw.get)
        codes = ["oedo newton", "oedo lbfgs"]
        oedo_rows = [c for c in med if c.startswith("oedo")]
        if oedo_rows:  # and oedo's best row, as LAMMPS's best is its best setting
            fastest = min(oedo_rows, key=med.get)
            if fastest not in codes:
                codes.append(fastest)
        for code in codes:
            if code not in med:
                if code in groups:
                    failed = [r for r in groups[code] if not r.get("converged")]
                    killed = next((r for r in failed if r["status"].startswith("timeout")), None)
                    bound = (f": oedo more than {killed['cpu'] / med[best]:.3g}x slower (the {killed['cpu']:.0f} s "
                             f"of CPU it had when stopped)" if killed else "")
                    lines.append(f"N={n} phi={phi:g}: {code} did not converge from seed "
                                 f"{', '.join(str(r['seed']) for r in failed) or '(missing)'} "
                                 f"({failed[0]['status'] if failed else 'not run'}); LAMMPS best {best} "
                                 f"{med[best]:.3f} s{bound}")
                continue
            s = med[best] / med[code]
            w = medw[bestw] / medw[code]
            pair = [b["solver"] / o["solver"] for b, o in zip(groups[best], groups[code])]
            spread = f"; per start {min(pair):.3g}-{max(pair):.3g}" if len(pair) > 1 else ""
            tgt = f"; target {target:g}x: {'MET' if s >= target else 'not met'}" if target else ""
            lines.append(f"N={n} phi={phi:g}: speed-up of {code} over LAMMPS best = {s:.3g} ("
                         f"{over}: {best} {med[best]:.3f} s / oedo {med[code]:.3f} s; {describe(s)}{spread}); "
                         f"wall {w:.3g} ({bestw} {medw[bestw]:.3f} s / oedo {medw[code]:.3f} s){tgt}")
    return lines


def write_markdown(path, rows, cases, meta):
    body = table_rows(rows)
    with open(path, "w") as f:
        f.write("# Peer benchmark results: oedo vs LAMMPS\n\n")
        f.write(f"- date: {meta['date']}\n- command: `{meta['command']}`\n- oedo: `{meta['oedo']}` ({meta['oedo_version']})\n")
        f.write(f"- LAMMPS: `{meta['lmp']}` ({meta['lmp_version']}), serial, no MPI launcher\n")
        f.write(f"- machine: {meta['machine']}; every run serial, OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1, "
                f"one run at a time; load average at the start {meta['load']}\n")
        seeds = meta.get("seeds", [meta.get("seed", 1)])
        f.write(f"- seeds {' '.join(map(str, seeds))} (one random start each), per-run timeout {meta['timeout']:g} s, target |F|_2 < {FTOL:g} k d\n\n")
        f.write("E/N and |F|_2 are recomputed from each code's final positions with one definition "
                "(analyze.py, exact law E = (1/2)(1 - r)^2). solver cpu s: oedo `cpu_seconds` of the step "
                "(solver only), LAMMPS `Loop time` of `minimize` times its `% CPU use`; solver wall s: oedo "
                "`wall_seconds` of the step, LAMMPS `Loop time`; wall s and cpu s: the whole command "
                "(start-up, input, output included; cpu = user + sys). The ratio columns divide by oedo "
                "Newton's time of the same case: above 1 means slower than oedo Newton. oedo iterations are "
                "Newton steps or L-BFGS iterations; LAMMPS iterations and force evaluations are from its "
                "log. The speed-ups below compare solver CPU time (and whole-command wall time).\n\n")
        esc = lambda c: c.replace("|", "\\|")  # noqa: E731  (a literal | would split the cell)
        f.write("| " + " | ".join(map(esc, HEADER)) + " |\n|" + "---|" * len(HEADER) + "\n")
        for b in body:
            f.write("| " + " | ".join(map(esc, b)) + " |\n")
        f.write("\nSettings of each row:\n\n")
        seen = set()
        for r in rows:
            if r["code"] not in seen:
                seen.add(r["code"])
                f.write(f"- {r['code']}: {r['setting']}\n")
        f.write("\nCode-reported values (the codes' own final energy and force 2-norm):\n\n")
        f.write("| N | phi | code | E/N (code) | E/N (recomputed) | \\|F\\|_2 (code) | \\|F\\|_2 (recomputed) | contacts | "
                "load average at start |\n|---|---|---|---|---|---|---|---|---|\n")
        for r in rows:
            ec = r.get("energy_code")
            f.write(f"| {r['N']} | {r['phi']:g} | {r['code']} | {fmt(ec / r['N'] if ec is not None else None, '.10e')} | "
                    f"{fmt(r.get('epp'), '.10e')} | {fmt(r.get('fnorm_code'), '.2e')} | {fmt(r.get('fnorm'), '.2e')} | "
                    f"{fmt(r.get('contacts'), 'd')} | {fmt(r.get('load'), '.2f')} |\n")
        f.write("\nMedians over the starts (a minimizer's median counts the starts it converged from):\n\n")
        f.write("| " + " | ".join(MEDIANS_HEADER) + " |\n|" + "---|" * len(MEDIANS_HEADER) + "\n")
        for b in medians_table(cases):
            f.write("| " + " | ".join(map(esc, b)) + " |\n")
        f.write("\nSummary (medians over the starts; a minimizer counts only if it converged from every start):\n\n")
        for line in summaries(cases):
            f.write(f"- {line}\n")


def version_of(cmd):
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=60, input="").stdout
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return out


def run_start(n, phi, seed, oedo, oedo_kinds, lmp, lmp_configs, work, timeout):
    """Every oedo and LAMMPS row from one random start, one run after another."""
    prefix, box = make_starts(n, phi, seed, work)
    rows = []

    def done(row, load):
        row.update({"N": n, "phi": phi, "seed": seed, "load": load})
        rows.append(row)
        print(f"  N={n} phi={phi:g} seed {seed} {row['code']}: {row['status']}, solver {fmt(row.get('solver'), '.3f')} s, "
              f"wall {row['wall']:.3f} s, |F|_2 {fmt(row.get('fnorm'), '.2e')}", flush=True)

    for kind in oedo_kinds:
        load = os.getloadavg()[0]
        done(run_oedo(oedo, kind, prefix + ".txt", box, n, work, f"oedo_{kind}_N{n}_phi{phi:g}_s{seed}", timeout), load)
    for name in lmp_configs:
        load = os.getloadavg()[0]
        done(run_lammps(lmp, name, prefix + ".data", work, f"lammps_{name}_N{n}_phi{phi:g}_s{seed}", timeout), load)
    ref = next((r for r in rows if r["code"] == "oedo newton" and r.get("solver")), None)
    for r in rows:
        r["ref"] = {"solver": ref["solver"], "wall": ref["wall"]} if ref else None
    return rows


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, nargs="+", default=[1000, 4000])
    ap.add_argument("--phi", type=float, nargs="+", default=[0.645, 0.70])
    ap.add_argument("--seeds", "--seed", dest="seeds", type=int, nargs="+", default=[1],
                    help="one random start per seed; the summary compares medians over them")
    ap.add_argument("--timeout", type=float, default=float(os.environ.get("PEER_TIMEOUT", 600)))
    ap.add_argument("--work", default=None)
    ap.add_argument("--lammps", default=os.environ.get("PEER_LAMMPS", DEFAULT_LAMMPS))
    ap.add_argument("--oedo", default=os.environ.get("PEER_OEDO", ",".join(OEDO_KINDS)))
    ap.add_argument("--results", default=os.path.join(HERE, "results.md"))
    ap.add_argument("--from-json", nargs="+", metavar="ROWS_JSON",
                    help="run nothing: rebuild the table and --results from the rows.json of earlier runs")
    args = ap.parse_args()

    if args.from_json:
        rows, cases, meta = [], {}, None
        for path in args.from_json:
            saved = json.load(open(path))
            if meta is None:
                meta = dict(saved["meta"])
                meta["command"] = "merged by peer.py --from-json from: " + saved["meta"]["command"]
            elif saved["meta"]["command"] not in meta["command"]:
                meta["command"] += "; " + saved["meta"]["command"]
                meta["date"] += ", " + saved["meta"]["date"]
            for r in saved["rows"]:
                r.setdefault("seed", saved["meta"].get("seed", 1))  # rows of single-start runs
                rows.append(r)
                cases.setdefault((r["N"], r["phi"]), []).append(r)
        meta["seeds"] = sorted({r["seed"] for r in rows})
        rows.sort(key=lambda r: (r["N"], r["phi"], r["seed"], not r["code"].startswith("oedo")))
        for case in cases.values():  # rows of a run without oedo take the reference of another
            for seed in {r["seed"] for r in case}:
                start = [r for r in case if r["seed"] == seed]
                ref = next((r for r in start if r["code"] == "oedo newton" and r.get("solver")), None)
                for r in start:
                    r["ref"] = {"solver": ref["solver"], "wall": ref["wall"]} if ref else None
        write_markdown(args.results, rows, cases, meta)
        print_text(rows)
        print()
        for line in summaries(cases):
            print(line)
        return 0

    oedo = os.environ.get("OEDO", os.path.join(REPO, "build", "oedo"))
    lmp = os.environ.get("LMP", "lmp")
    if not os.access(oedo, os.X_OK):
        print(f"peer: no oedo binary at {oedo} (set OEDO)", file=sys.stderr)
        return 2
    lmp_configs = [c for c in args.lammps.split(",") if c]
    oedo_kinds = [c for c in args.oedo.split(",") if c]
    for c in oedo_kinds:
        if c not in OEDO_KINDS:
            print(f"peer: unknown oedo setting {c}; known: {', '.join(OEDO_KINDS)}", file=sys.stderr)
            return 2
    for c in lmp_configs:
        if c not in LAMMPS_CONFIGS:
            print(f"peer: unknown LAMMPS config {c}; known: {', '.join(LAMMPS_CONFIGS)}", file=sys.stderr)
            return 2
    work = args.work or __import__("tempfile").mkdtemp(prefix="oedo-peer.", dir="/tmp")
    os.makedirs(work, exist_ok=True)

    lmp_help = version_of([lmp, "-h"])
    m = re.search(r"Large-scale Atomic/Molecular Massively Parallel Simulator - (.*)", lmp_help)
    dpkg = version_of(["dpkg-query", "-W", "-f", "${Version}", "lammps"]).strip()
    meta = {
        "date": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
        "command": " ".join(shlex.quote(a) for a in [f"OEDO={oedo}", "bench/peer/run_peer.sh", *sys.argv[1:]]),
        "oedo": oedo, "oedo_version": "; ".join(line for line in version_of([oedo, "--version"]).splitlines() if line) or "unknown",
        "lmp": lmp, "lmp_version": (m.group(1).strip() if m else "unknown") + (f", Debian package lammps {dpkg}" if dpkg else ""),
        "machine": f"{platform.node()} {platform.machine()}, {os.cpu_count()} cores",
        "load": " ".join(f"{x:.2f}" for x in os.getloadavg()), "seeds": args.seeds, "timeout": args.timeout,
    }
    print(f"peer: work files in {work}; oedo {oedo}; LAMMPS {lmp} ({meta['lmp_version']})", flush=True)

    rows, cases = [], {}
    for n in args.n:
        for phi in args.phi:
            cases[(n, phi)] = []
            for seed in args.seeds:
                start = run_start(n, phi, seed, oedo, oedo_kinds, lmp, lmp_configs, work, args.timeout)
                rows += start
                cases[(n, phi)] += start
                write_markdown(args.results, rows, cases, meta)  # partial results survive an interruption
                with open(os.path.join(work, "rows.json"), "w") as f:
                    json.dump({"meta": meta, "rows": rows}, f, indent=1)

    print()
    print_text(rows)
    print()
    for line in summaries(cases):
        print(line)
    print(f"\nresults written to {args.results}; work files in {work}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
