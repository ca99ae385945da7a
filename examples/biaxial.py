"""Biaxial test with gcd in the static limit: the paper's section 5.2 (Figs. 10-12).

    yade-double -n -x examples/biaxial.py --out DIR [--particles 1000] [--mu 0.577] [--steps 150]
                                                    [--strain 0.15] [--sigma3 125] [--compression-steps 120]

A square specimen of about 1,000 discs (d_max/d_min = 2.3) is compressed isotropically to sigma3 with gcd
(frictionless dynamic steps), then sheared in the static limit (eq. 35): the top platen moves down in equal
increments to an axial strain of 15 %, the right platen is force-controlled at sigma3 times the current
height. Writes to DIR: the stress-ratio and volumetric-strain curves (PNG, CSV), the initial and final
configuration (PNG) and summary.json. --particles 26000 runs the paper's large specimen (Figs. 13-14).
"""
import argparse
import csv
import json
import os
import sys

import yade

from gcd import biaxial

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402


def parseArgs(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    biaxial.addArguments(p)
    return p.parse_args(argv)


def configuration(O, spec, path, title, colour):
    d = [(O.bodies[i].state.pos[0], O.bodies[i].state.pos[1], O.bodies[i].shape.radius) for i in spec.discs]
    fig, ax = plt.subplots(figsize=(6, 6))
    ax.add_collection(PatchCollection([Circle((x, y), r) for x, y, r in d], facecolor=colour, edgecolor="k",
                                      linewidth=0.2))
    W, H = spec.width(O), spec.height(O)
    ax.plot([0, W, W, 0, 0], [0, 0, H, H, 0], "k-", lw=1.5)
    ax.set_xlim(-0.05 * W, 1.15 * W)
    ax.set_ylim(-0.05 * H, 1.1 * H)
    ax.set_aspect("equal")
    ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv):
    args = parseArgs(argv)
    os.makedirs(args.out, exist_ok=True)
    O = yade.wrapper.Omega()
    spec, prep = biaxial.specimenFromArguments(O, args)
    W0 = spec.width(O)
    porosity0 = spec.porosity(O)
    # Colour by initial column, to see the deformation field (Fig. 12).
    xs = [O.bodies[i].state.pos[0] for i in spec.discs]
    colour = [("#2e86c1" if int(x / W0 * 10) % 2 else "#f5b041") for x in xs]
    configuration(O, spec, os.path.join(args.out, "initial.png"), "initial, porosity %.3f" % porosity0, colour)

    res = biaxial.shearStatic(O, spec, steps=args.steps, strain=args.strain, sigma3=args.sigma3,
                              log=lambda line: print(line, flush=True))
    rows, iterations, failed, stepTimes = res["rows"], res["iterations"], res["failed"], res["stepSeconds"]
    wallTime = res["wallTime"]
    configuration(O, spec, os.path.join(args.out, "final.png"),
                  "axial strain %.3f" % (rows[-1][0] if rows else 0.0), colour)
    with open(os.path.join(args.out, "curves.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["axial_strain", "sigma1", "sigma3", "sin_phi", "phi_deg", "volumetric_strain"])
        for r in rows:
            w.writerow(["%.6g" % v for v in r])
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(6, 7), sharex=True)
    a1.plot([r[0] for r in rows], [r[3] for r in rows], "b-")
    a1.set_ylabel("sin phi = (s1 - s3)/(s1 + s3)")
    a1.set_title("biaxial test, %d discs, mu = %.3f" % (len(spec.discs), args.mu))
    a1.grid(True)
    a2.plot([r[0] for r in rows], [r[5] for r in rows], "r-")
    a2.set_xlabel("axial strain")
    a2.set_ylabel("volumetric strain (dilation > 0)")
    a2.grid(True)
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "curves.png"), dpi=120)
    plt.close(fig)
    phis = [r[4] for r in rows]
    tail = [r[4] for r in rows if r[0] >= 0.8 * args.strain] or phis[-1:]
    summary = {
        "particles": len(spec.discs),
        "steps": len(rows),
        "mu": args.mu,
        "sigma3": args.sigma3,
        "initial_porosity": porosity0,
        "peak_friction_angle_deg": max(phis) if phis else None,
        "residual_friction_angle_deg": sum(tail) / len(tail) if tail else None,
        "wall_time_s": wallTime,
        "preparation_time_s": prep,
        "seconds_per_step": sum(stepTimes) / max(1, len(stepTimes)),
        "ipm_iterations_mean": sum(iterations) / max(1, len(iterations)),
        "ipm_iterations_max": max(iterations) if iterations else 0,
        "failed_steps": failed,
    }
    with open(os.path.join(args.out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    print(json.dumps(summary), flush=True)


main(sys.argv[1:])
