#!/usr/bin/env python3
"""gcd's interior-point solver against CVXOPT's coneqp (a general-purpose sparse conic QP solver on CHOLMOD)
on the same step's program, one run per size.

    /usr/bin/python3 bench/vs_cvxopt.py [--particles N ...] [--build build] [--keep DIR] [--dimension 2|3]

For every size, gcd-bench exports the program of one dynamic step of its settled packing (the stored format
of docs/problem-format.md); gcd-solve solves the file, and CVXOPT solves the same rows and cones (orthant rows
first, as it wants them) from the same file, with its default tolerances. Prints one JSON line per size:
particles, rows, unknowns, gcd_seconds, gcd_iterations, cvxopt_seconds, cvxopt_iterations, ratio
(cvxopt / gcd), objective_rel_diff (|difference| / max(1, |CVXOPT's objective|)), cvxopt_gap (CVXOPT's
duality gap, the scale below which the objectives cannot be told apart) and the largest difference of the
unknowns (mean radii); and the same for gcd at a tighter tolerance (--tight, 1e-9 by default: gcd's default
1e-6 bounds the force-weighted mean gap, which leaves lightly loaded contacts less converged than CVXOPT's
absolute duality gap does). Both times are of the solve alone, reading and conversion excluded (gcd-solve's
own figure includes its symbolic analysis). Not a test: its figures go into issue notes. Needs Debian's
python3-cvxopt.

Like for like, CVXOPT's CHOLMOD runs without the OpenMP team of four threads that CHOLMOD's supernodal
factorisation starts whatever OMP_NUM_THREADS says (gcd keeps it out of its own factorisations): the script
sets OMP_THREAD_LIMIT=1 (unless it is set) before CVXOPT is loaded. On two cores that team made CVXOPT's
26,000-disc solve 120 s instead of 51 s.
"""
import os

os.environ.setdefault("OMP_THREAD_LIMIT", "1")  # before libgomp is loaded (with CVXOPT's CHOLMOD)

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import time

import numpy

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def exportStep(build, particles, dimension, directory):
    """gcd-bench's one-step program for `particles`, written to directory/bench-N.json."""
    subprocess.run([os.path.join(build, "bench", "gcd-bench"), "--particles", str(particles), "--dimension",
                    str(dimension), "--export", directory], check=True, capture_output=True, text=True)
    path = os.path.join(directory, "bench-%d.json" % particles)
    if not os.path.exists(path):
        raise RuntimeError("gcd-bench wrote no %s (a force-form step?)" % path)
    return path


def gcdSolve(build, path, solutionPath, tolerance=None):
    extra = ["--tolerance", repr(tolerance)] if tolerance else []
    out = subprocess.run([os.path.join(build, "bench", "gcd-solve"), path, "--write-solution", solutionPath] + extra,
                         check=True, capture_output=True, text=True)
    info = json.loads(out.stdout)
    with open(solutionPath) as f:
        info["y"] = numpy.array(json.load(f)["y"])
    return info


def cvxoptSolve(pb):
    """coneqp on the conic program of a stored file: minimise 1/2 y'Hy - f'y s.t. g - A y in K."""
    from cvxopt import matrix, solvers, spmatrix
    if "cones" not in pb:
        raise RuntimeError("a force-form (LCP) file: CVXOPT solves only the conic programs")
    solvers.options.update({"show_progress": False, "maxiters": 200})
    start = numpy.cumsum([0] + [c["size"] for c in pb["cones"]])

    def rowsOf(kind):
        return [r for k, c in enumerate(pb["cones"]) if c["kind"] == kind for r in range(start[k], start[k + 1])]

    orthant, soc = rowsOf("orthant"), rowsOf("soc")
    order = numpy.array(orthant + soc, dtype=int)
    where = numpy.empty(len(order), dtype=int)
    where[order] = numpy.arange(len(order))
    n, m = pb["n"], pb["A"]["m"]
    H = pb.get("H", {"rows": [], "cols": [], "vals": []})
    rows, cols, vals = list(H["rows"]), list(H["cols"]), list(H["vals"])
    # The file holds H's upper triangle; CVXOPT reads the lower triangle of P.
    P = spmatrix(vals, [max(r, c) for r, c in zip(rows, cols)], [min(r, c) for r, c in zip(rows, cols)], (n, n))
    A = pb["A"]
    G = spmatrix(A["vals"], [int(where[r]) for r in A["rows"]], A["cols"], (m, n))
    h = matrix(numpy.asarray(pb["g"], dtype=float)[order])
    dims = {"l": len(orthant), "q": [c["size"] for c in pb["cones"] if c["kind"] == "soc"], "s": []}
    t0 = time.perf_counter()
    sol = solvers.coneqp(P, matrix(-numpy.asarray(pb["f"], dtype=float)), G, h, dims)
    seconds = time.perf_counter() - t0
    y = numpy.array(sol["x"]).ravel()
    return {"status": sol["status"], "seconds": seconds, "iterations": sol["iterations"], "y": y,
            "objective": sol["primal objective"], "gap": sol["gap"]}


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--particles", type=int, nargs="+", default=[1500, 10000, 26000])
    p.add_argument("--dimension", type=int, default=2, choices=[2, 3])
    p.add_argument("--build", default=os.path.join(ROOT, "build"))
    p.add_argument("--keep", help="keep the exported programs in this directory")
    p.add_argument("--tight", type=float, default=1e-9, help="gcd's second, tighter tolerance")
    args = p.parse_args(argv)
    directory = args.keep or tempfile.mkdtemp(prefix="gcd-vs-cvxopt-")
    os.makedirs(directory, exist_ok=True)
    for n in args.particles:
        path = exportStep(args.build, n, args.dimension, directory)
        solution = os.path.join(directory, "gcd-%d.solution.json" % n)
        g = gcdSolve(args.build, path, solution)
        t = gcdSolve(args.build, path, solution, args.tight)
        with open(path) as f:
            pb = json.load(f)
        c = cvxoptSolve(pb)
        line = {"particles": n, "dimension": args.dimension, "rows": pb["A"]["m"], "unknowns": pb["n"],
                "gcd_status": g["status"], "gcd_seconds": g["seconds"], "gcd_iterations": g["iterations"],
                "cvxopt_status": c["status"], "cvxopt_seconds": round(c["seconds"], 6),
                "cvxopt_iterations": c["iterations"], "ratio": round(c["seconds"] / g["seconds"], 2),
                "objective_gcd": g["objective"], "objective_cvxopt": c["objective"],
                "objective_rel_diff": abs(g["objective"] - c["objective"]) / max(1.0, abs(c["objective"])),
                "cvxopt_gap": c["gap"], "max_unknown_diff": float(numpy.abs(g["y"] - c["y"]).max()),
                "tight_tolerance": args.tight, "gcd_tight_status": t["status"], "gcd_tight_seconds": t["seconds"],
                "gcd_tight_iterations": t["iterations"], "ratio_tight": round(c["seconds"] / t["seconds"], 2),
                "objective_tight_rel_diff": abs(t["objective"] - c["objective"]) / max(1.0, abs(c["objective"])),
                "max_unknown_diff_tight": float(numpy.abs(t["y"] - c["y"]).max())}
        print(json.dumps(line), flush=True)
    if not args.keep:
        shutil.rmtree(directory)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
