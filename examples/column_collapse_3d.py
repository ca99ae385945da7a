"""Axisymmetric collapse of a granular column of spheres with gcd in 3D, against Lube et al. (2004).

    yade-double -n -x examples/column_collapse_3d.py --out DIR [--particles 3000] [--aspect 1.0] [--mu 0.5]
        [--size-ratio 1.5] [--dt-bar 0.04] [--tbar-min 4] [--tbar-max 12] [--seed 1]
        [--rotations free|locked] [--dilation NU] [--eta ETA] [--soft-young E]
        [--soft-law hertz-mindlin|viscoelastic]

(or /usr/bin/python3 examples/column_collapse_3d.py ... with PYTHONPATH holding gcd and YADE's py).

A dense packing is built in a square box (sequential deposition, gcd.depositSpheres, then a few frictionless
gcd steps), the spheres inside the radius R0 of the box's axis are kept and the rest removed with the box's
side walls: a column of aspect ratio a = h0/R0 standing on a floor with the grains' friction mu. It is
released at t = 0 and followed in steps of dt-bar = dt / sqrt(h0/g) until the deposit is at rest (after
t-bar = tbar-min, its kinetic energy below 1e-4 of the potential energy released) or t-bar = tbar-max.

The run-out (R_inf - R0)/R0 is measured two ways: the front of the deposit connected to the pile's centre
(gaps below 0.1 mean radius), and the 99th percentile of the spheres' radial fronts; the final height
H_inf/R0 is the top of the connected deposit. Lube, Huppert, Sparks & Hallworth (2004, J. Fluid Mech. 508,
175-199) found for axisymmetric collapses of sand (R_inf - R0)/R0 = 1.24 a for a < 1.7 and 1.6 a^(1/2)
above. Free-rolling rigid spheres (no rolling resistance) are expected to run out further; --rotations
locked (the engine's rolling=False: no sphere turns) bounds the other side, what rolling resistance can do.

--soft-young E runs the same column with YADE's own soft-contact DEM instead (gcd.softdem's --soft-law:
hertz-mindlin by default, whose frictional impacts are gcd's, or viscoelastic, whose are nearly frictionless;
restitution 0.01 as for gcd's theta = 1, Young's modulus E, the law's step), checked for rest every dt-bar:
the like-for-like comparison in the rigid limit (run two stiffnesses to see it reached). With --eta the
Hertz-Mindlin law carries YADE's rolling resistance (includeMoment: a bending moment up to eta (r1 + r2)/2
|F_n|, elastic below it; the walls become Boxes, gcd.softdem).

Writes to DIR: snapshots (side view of a central slice and top view) at t-bar = 0, 1, 2, 4 and the end,
final_deposit.png, profile.csv (height of the deposit against the radius), VTK files of the spheres, and
summary.json (particles, aspect_ratio, R0, h0, runout_connected, runout_p99, final_height, lube_runout,
steps, iterations, failed/split steps, max_penetration, at_rest, wall time); a line per step.
"""
import argparse
import json
import math
import os
import sys
import time

import numpy

import yade
from yade import export

import gcd
from gcd import spheres

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def parseArgs(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    spheres.addCollapseArguments(p, particles=3000, aspect=1.0)
    p.add_argument("--soft-young", type=float, default=None,
                   help="run the same column with YADE's soft-contact DEM of this Young's modulus instead "
                        "of gcd (gcd.softdem, restitution of theta = 1; checked every dt-bar for rest)")
    p.add_argument("--soft-law", choices=("hertz-mindlin", "viscoelastic"), default="hertz-mindlin",
                   help="gcd.softdem law of --soft-young: hertz-mindlin (damped in both directions, its frictional "
                        "impacts are gcd's) or viscoelastic (no tangential damper: nearly frictionless impacts)")
    args = p.parse_args(argv)
    if args.soft_young and args.eta > 0 and args.soft_law != "hertz-mindlin":
        p.error("--eta with --soft-young needs --soft-law hertz-mindlin (the viscoelastic law has no rolling "
                "resistance)")
    return args


def runSoft(O, ids, args, tscale, onSnapshot):
    """The column with YADE's soft DEM (gcd.softdem's --soft-law with the restitution of theta = 1 and its
    step), stepped in chunks of dt-bar, with spheres.run's rest rule and snapshots."""
    from gcd import softdem
    softdem.useEngine(O, "soft", gravity=(0, 0, -9.81), young=args.soft_young, law=args.soft_law,
                      restitution=softdem.restitutionOf(1.0), eta=args.eta if args.eta > 0 else None)
    chunk = max(1, int(round(args.dt_bar * tscale / O.dt)))
    rec = spheres.runSoft(O, ids, chunk, tscale, args.tbar_min, args.tbar_max, snapshots=(0.0, 1.0, 2.0, 4.0),
                          onSnapshot=onSnapshot)
    return rec, O.iter


def lubeRunout(a):
    """Lube et al. (2004), axisymmetric: (R_inf - R0)/R0."""
    return 1.24 * a if a < 1.7 else 1.6 * math.sqrt(a)


def buildColumn(O, args):
    """The column: ids of its spheres, R0, h0, the axis (x, y), the floor id and its porosity (bulk: the inner
    80 % of the radius, 10-90 % of the height). R0 is sized for --particles at a porosity of 0.45; the densified
    packing is then cut to the cylinder of radius R0 and height a R0, so the aspect ratio is the one asked."""
    O.reset()
    volume = args.particles * spheres.meanVolume(args.rmean, args.size_ratio) / (1.0 - 0.45)
    R0 = (volume / (math.pi * args.aspect)) ** (1.0 / 3.0)
    h0 = args.aspect * R0
    side = 2.0 * R0 + 2.0 * args.rmean
    grains = O.materials.append(yade.wrapper.FrictMat(young=1e7, poisson=0.3, frictionAngle=math.atan(args.mu),
                                                      density=2600.0, label="grains"))
    smooth = O.materials.append(yade.wrapper.FrictMat(young=1e7, poisson=0.3, frictionAngle=0.0, density=2600.0,
                                                      label="smooth"))
    # Enough spheres for the box to stand above h0 once densified: the cylinder keeps pi/4 of them.
    count = int(round(args.particles * side * side / (math.pi * R0 * R0) * 1.15))
    ids = spheres.appendSpheres(O, count, args.rmean, args.size_ratio, side, side, grains, args.seed)
    floor, walls = spheres.boxWalls(O, side, side, grains, smooth)
    spheres.densify(O, ids, steps=args.densify_steps)
    axis = numpy.array([0.5 * side, 0.5 * side])
    d = spheres.arrays(O, ids)
    radial = numpy.hypot(d[:, 0] - axis[0], d[:, 1] - axis[1])
    inside = (radial + d[:, 3] <= R0) & (d[:, 2] + d[:, 3] <= h0)
    for i, k in zip(ids, inside):
        if not k:
            O.bodies.erase(i)
    for w in walls:
        O.bodies.erase(w)
    keep = [i for i, k in zip(ids, inside) if k]
    d = spheres.arrays(O, keep)
    h0 = (d[:, 2] + d[:, 3]).max()
    return keep, R0, h0, axis, floor, bulkPorosity(d, axis, 0.8 * R0, 0.1 * h0, 0.9 * h0)


def bulkPorosity(d, axis, radius, z0, z1, samples=20000):
    """Porosity of the cylinder of `radius` about the axis between heights z0 and z1, by deterministic
    sampling."""
    from scipy.spatial import cKDTree
    rnd = numpy.random.RandomState(5)
    rr = radius * numpy.sqrt(rnd.rand(samples))
    th = 2 * math.pi * rnd.rand(samples)
    pts = numpy.column_stack([axis[0] + rr * numpy.cos(th), axis[1] + rr * numpy.sin(th),
                              z0 + (z1 - z0) * rnd.rand(samples)])
    tree = cKDTree(d[:, :3])
    dist, idx = tree.query(pts, k=8)
    inside = (dist < d[idx, 3]).any(axis=1)
    return 1.0 - inside.mean()


def measure(O, ids, axis, R0, rMean):
    """(runout connected, runout p99, height, connected indices, radial fronts) of the deposit."""
    d = spheres.arrays(O, ids)
    radial = numpy.hypot(d[:, 0] - axis[0], d[:, 1] - axis[1])
    seeds = [int(numpy.argmin(radial + 10 * d[:, 2]))]  # a floor sphere at the centre
    keep = spheres.connected(d, seeds, rMean)
    fronts = radial + d[:, 3]
    connectedFront = fronts[keep].max()
    height = (d[keep, 2] + d[keep, 3]).max()
    return ((connectedFront - R0) / R0, (numpy.percentile(fronts, 99) - R0) / R0, height / R0, keep, fronts)


def main(argv):
    args = parseArgs(argv)
    os.makedirs(args.out, exist_ok=True)
    O = yade.wrapper.Omega()
    g = 9.81
    t0 = time.time()
    ids, R0, h0, axis, floor, porosity0 = buildColumn(O, args)
    prep = time.time() - t0
    a = h0 / R0
    tscale = math.sqrt(h0 / g)
    print("column: %d spheres, R0 = %.4g m, h0 = %.4g m, a = %.3f, porosity %.3f (built in %.1f s)"
          % (len(ids), R0, h0, a, porosity0, prep), flush=True)
    z0 = spheres.arrays(O, ids)[:, 2]
    colours = [("#c0392b" if int(z / h0 * 8) % 2 else "#f4d03f") for z in z0]
    engine = gcd.ContactDynamicsEngine(gravity=(0, 0, -g), rolling=args.rotations == "free",
                                       dilation=args.dilation,
                                       rollingResistance=args.eta, label="gcdColumn3d")
    O.engines = [engine]
    vtk = export.VTKExporter(os.path.join(args.out, "spheres"))
    reach = R0 * (1.0 + 1.5 * lubeRunout(a) + 0.5)

    def picture(path, title):
        d = spheres.arrays(O, ids)
        fig, (side, top) = plt.subplots(1, 2, figsize=(13, 5.2), gridspec_kw={"width_ratios": [1.6, 1]})
        central = numpy.abs(d[:, 1] - axis[1]) < 0.3 * R0
        spheres.drawSpheres(side, d[central], d[central, 3], [c for c, k in zip(colours, central) if k], "xz")
        side.plot([axis[0] - reach, axis[0] + reach], [0, 0], "k-", lw=1)
        side.set_xlim(axis[0] - reach, axis[0] + reach)
        side.set_ylim(-0.02 * h0, 1.05 * h0)
        side.set_aspect("equal")
        side.set_xlabel("x [m]")
        side.set_ylabel("z [m]")
        side.set_title("side: the slice |y - y_axis| < 0.3 R0")
        spheres.drawSpheres(top, d, d[:, 3], colours, "xy")
        top.add_patch(plt.Circle(tuple(axis), R0, fill=False, ls="--", color="k"))
        top.add_patch(plt.Circle(tuple(axis), R0 * (1 + lubeRunout(a)), fill=False, ls=":", color="b"))
        top.set_xlim(axis[0] - reach, axis[0] + reach)
        top.set_ylim(axis[1] - reach, axis[1] + reach)
        top.set_aspect("equal")
        top.set_title("top (dashed: R0; dotted: Lube et al. 2004)")
        fig.suptitle(title)
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)

    def snapshot(tbar):
        if tbar is None:
            return
        picture(os.path.join(args.out, "snapshot_t%.2f.png" % tbar), "t-bar = %.2f (a = %.2f, %d spheres)"
                % (tbar, a, len(ids)))
        vtk.exportSpheres(ids=ids, what=dict(vel="b.state.vel", angVel="b.state.angVel"))

    if args.soft_young:
        rec, softSteps = runSoft(O, ids, args, tscale, snapshot)
    else:
        rec = spheres.run(O, engine, ids, args.dt_bar * tscale, tscale, args.tbar_min, args.tbar_max,
                          snapshots=(0.0, 1.0, 2.0, 4.0), onSnapshot=snapshot)
    runout, runout99, height, keep, fronts = measure(O, ids, axis, R0, args.rmean)
    picture(os.path.join(args.out, "final_deposit.png"),
            "final deposit at t-bar = %.2f: run-out %.2f (connected) / %.2f (p99), H/R0 = %.2f; Lube: %.2f"
            % (O.time / tscale, runout, runout99, height, lubeRunout(a)))
    d = spheres.arrays(O, ids)
    radial = numpy.hypot(d[:, 0] - axis[0], d[:, 1] - axis[1])
    spheres.writeProfile(os.path.join(args.out, "profile.csv"), radial, d, 2 * args.rmean, R0, ("r", "height"))
    summary = {"particles": len(ids), "aspect_ratio": a, "R0": R0, "h0": h0, "mu": args.mu,
               "rotations": args.rotations, "dilation": args.dilation, "eta": args.eta, "dt_bar": args.dt_bar,
               "tbar_end": O.time / tscale, "runout_connected": runout, "runout_p99": runout99,
               "final_height": height, "lube_runout": lubeRunout(a), "initial_porosity": porosity0,
               "preparation_time_s": prep, "connected_fraction": len(keep) / float(len(ids))}
    if args.soft_young:
        summary.update({"engine": "soft", "law": args.soft_law, "young": args.soft_young, "soft_steps": softSteps,
                        "soft_dt": O.dt, "at_rest": rec.atRest, "wall_time_s": rec.wallTime,
                        "final_kinetic_over_released": rec.energy[-1] if rec.energy else None})
    else:
        summary["engine"] = "gcd"
        summary.update(spheres.summaryOf(rec))
    with open(os.path.join(args.out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    print(json.dumps(summary), flush=True)


main(sys.argv[1:])
