"""The column collapse with gcd and with YADE's soft-contact DEM, from the same initial packing.

    yade-double -n -x examples/compare_soft_dem.py --out DIR [--particles 1500] [--youngs 1e7 7e10]
                                                   [--max-soft-steps 100000] [--case column biaxial]

Runs gcd (100 steps of dt-bar = 0.04 to t-bar = 4) and the soft engines for each Young's modulus to the same
physical time. A soft run that would need more than --max-soft-steps steps is run for that many steps and
its wall time extrapolated by steps (`extrapolated: true`; no runout then). Writes deposits.png (deposits
overlaid), profiles.png (surface profiles) and summary.json with one entry per run. The biaxial case shears
one isotropically compressed specimen with gcd (static limit) and with the soft engines (top wall at a
quasi-static speed, right wall servo-controlled to sigma3): biaxial_curves.png, and `biaxial_runs` in
summary.json.
"""
import argparse
import json
import math
import os
import sys
import time

import yade

from gcd import biaxial, collapse, softdem

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402


def parseArgs(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", required=True)
    p.add_argument("--particles", type=int, default=1500)
    p.add_argument("--aspect", type=float, default=1.42)
    p.add_argument("--mu", type=float, default=0.5)
    p.add_argument("--steps", type=int, default=100, help="gcd steps to t-bar")
    p.add_argument("--tbar", type=float, default=4.0)
    p.add_argument("--youngs", type=float, nargs="+", default=[1e7, 7e10])
    p.add_argument("--max-soft-steps", type=int, default=100000)
    p.add_argument("--case", nargs="+", choices=["column", "biaxial"], default=["column", "biaxial"])
    p.add_argument("--biaxial-particles", type=int, default=1000)
    p.add_argument("--biaxial-steps", type=int, default=150, help="gcd static increments")
    p.add_argument("--biaxial-max-soft-steps", type=int, default=200000)
    return p.parse_args(argv)


def biaxialCase(O, args):
    """The biaxial test with gcd (static limit) and with YADE's soft DEM (servo-controlled walls), from the
    same isotropically compressed specimen. Returns the summary entries; writes biaxial_curves.png."""
    mu = math.tan(math.radians(30.0))
    spec = biaxial.buildSpecimen(O, particles=args.biaxial_particles)
    O.materials[spec.material].frictionAngle = math.atan(mu)
    O.saveTmp("biaxial")
    log = lambda line: print(line, flush=True)  # noqa: E731
    gcdRun = biaxial.shearStatic(O, spec, steps=args.biaxial_steps, log=log)
    O.loadTmp("biaxial")
    softRun = biaxial.shearSoft(O, spec, maxSteps=args.biaxial_max_soft_steps, log=log)
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(6.5, 7), sharex=True)
    for name, run, style in (("gcd (static limit)", gcdRun, "b-"),
                             ("soft DEM, E = %.3g" % softRun["young"], softRun, "r-")):
        rows = run["rows"]
        a1.plot([r[0] for r in rows], [r[3] for r in rows], style, label=name)
        a2.plot([r[0] for r in rows], [r[5] for r in rows], style, label=name)
    a1.set_ylabel("sin phi = (s1 - s3)/(s1 + s3)")
    a1.set_title("biaxial test, %d discs, mu = tan 30" % len(spec.discs))
    a1.grid(True)
    a1.legend()
    a2.set_xlabel("axial strain")
    a2.set_ylabel("volumetric strain (dilation > 0)")
    a2.grid(True)
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "biaxial_curves.png"), dpi=120)
    plt.close(fig)

    def angles(rows):
        phis = [r[4] for r in rows]
        strain = rows[-1][0] if rows else 0.0
        tail = [r[4] for r in rows if r[0] >= 0.8 * strain] or phis[-1:]
        return (max(phis) if phis else None), (sum(tail) / len(tail) if tail else None)

    entries = []
    for engine, run in (("gcd", gcdRun), ("soft", softRun)):
        peak, residual = angles(run["rows"])
        entries.append({"engine": engine, "young": run.get("young"), "steps": run.get("steps", len(run["rows"])),
                        "dt": run.get("dt", 1.0), "wall_time_s": run["wallTime"],
                        "extrapolated": run.get("extrapolated", False),
                        "axial_strain_reached": run["rows"][-1][0] if run["rows"] else 0.0,
                        "peak_friction_angle_deg": peak, "residual_friction_angle_deg": residual})
        print(json.dumps(entries[-1]), flush=True)
    return entries


def main(argv):
    args = parseArgs(argv)
    os.makedirs(args.out, exist_ok=True)
    O = yade.wrapper.Omega()
    biaxialRuns = biaxialCase(O, args) if "biaxial" in args.case else []
    if "column" not in args.case:
        with open(os.path.join(args.out, "summary.json"), "w") as f:
            json.dump({"runs": [], "biaxial_runs": biaxialRuns}, f, indent=2)
        return
    g = 9.81
    column = collapse.buildColumn(O, particles=args.particles, aspect=args.aspect, mu=args.mu)
    h0, L0 = column.height(O), column.width
    tscale = math.sqrt(h0 / g)
    T = args.tbar * tscale
    O.bodies.erase(column.gate)
    column.gate = None
    O.saveTmp("initial")

    runs, deposits = [], {}
    for spec in [("gcd", None)] + [("soft", y) for y in args.youngs]:
        engine, young = spec
        O.loadTmp("initial")
        if engine == "gcd":
            dt = softdem.useEngine(O, "gcd", gravity=(0, -g, 0), dt=T / args.steps)
        else:
            dt = softdem.useEngine(O, "soft", gravity=(0, -g, 0), young=young)
        steps = int(math.ceil(T / dt - 1e-9))
        todo = min(steps, args.max_soft_steps) if engine == "soft" else steps
        print("%s%s: dt = %.3g s, %d steps to t-bar = %.2f%s" % (
            engine, "" if young is None else " (young %.3g)" % young, dt, steps, args.tbar,
            "" if todo == steps else ", running %d and extrapolating" % todo), flush=True)
        t0 = time.time()
        O.run(todo, True)
        wall = time.time() - t0
        extrapolated = todo < steps
        entry = {"engine": engine, "young": young, "steps": steps, "dt": dt,
                 "wall_time_s": wall * steps / todo, "extrapolated": extrapolated,
                 "runout": None, "final_height": None}
        if not extrapolated:
            runout, height, keep = collapse.runoutAndHeight(O, column)
            entry["runout"], entry["final_height"] = runout, height
            d = collapse.discArrays(O, column.discs)
            deposits[entry["engine"] if young is None else "soft E=%.0e" % young] = (d, keep)
        runs.append(entry)
        print(json.dumps(entry), flush=True)

    colours = {0: "#c0392b", 1: "#2471a3", 2: "#28b463"}
    fig, ax = plt.subplots(figsize=(10, 3.5))
    for k, (name, (d, keep)) in enumerate(deposits.items()):
        ax.add_collection(PatchCollection([Circle((x, y), r) for x, y, r in d], facecolor="none",
                                          edgecolor=colours[k % 3], linewidth=0.4))
        ax.plot([], [], color=colours[k % 3], label=name)
    xmax = max((d[:, 0] + d[:, 2]).max() for d, _ in deposits.values())
    ax.set_xlim(0, 1.05 * xmax)
    ax.set_ylim(0, 1.1 * h0)
    ax.set_aspect("equal")
    ax.legend(loc="upper right")
    ax.set_title("final deposits at t/sqrt(h0/g) = %.1f, %d discs" % (args.tbar, len(column.discs)))
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "deposits.png"), dpi=130)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(8, 3.5))
    for k, (name, (d, keep)) in enumerate(deposits.items()):
        prof = collapse.surfaceProfile(d[keep], 2 * column.rMean)
        ax.plot([x / L0 for x, _ in prof], [h / L0 for _, h in prof], color=colours[k % 3], label=name)
    ax.set_xlabel("x / L0")
    ax.set_ylabel("surface height / L0")
    ax.grid(True)
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "profiles.png"), dpi=130)
    plt.close(fig)
    with open(os.path.join(args.out, "summary.json"), "w") as f:
        json.dump({"particles": len(column.discs), "aspect_ratio": h0 / L0, "t_bar": args.tbar, "runs": runs,
                   "biaxial_runs": biaxialRuns}, f, indent=2)


main(sys.argv[1:])
