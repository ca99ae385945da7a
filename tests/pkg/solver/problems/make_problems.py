"""Makes the stored regression problems of this directory (replayed by tests/pkg/solver/StoredProblemsTest.cpp).

    OMP_NUM_THREADS=1 PYTHONPATH=build/py:/usr/lib/x86_64-linux-gnu/yade-double/py \\
        /usr/bin/python3 tests/pkg/solver/problems/make_problems.py [--gcd-solve build/bench/gcd-solve]
        [--only NAME ...] [--expected-only]

Problems (the file format is docs/problem-format.md):
  column_1500_step10.json       the 11th step of the 1,500-disc column collapse (examples/column_collapse.py
                                defaults: a = 1.42, mu = 0.5, 100 steps to t-bar = 4), exported by the engine
  column_1500_coulomb_jam.json  the 15th step of the same column collapsed in 100 steps with Coulomb friction
                                (dilation 0, the default tangential spring), every step taken whole and
                                releaseJams 0: a step that stalls on one jammed contact (JamRelease.hpp)
  biaxial_500_static.json       the 5th static increment of a 500-disc biaxial test (gcd.biaxial defaults)
  biaxial_500_nu001.json        the same increment with dilation 0.01: the LCP in the force form, which
                                ends on the stall rule
  spheres_300_coulomb_rolling.json
                                a 3D step of a 300-sphere deposit released on a floor (the 5th) with Coulomb
                                friction (dilation 0, the default tangential spring) and rolling resistance
                                0.1: the force form with two second-order cones per contact
  socp_random_<k>.json          random feasible conic QPs with second-order cones of sizes 2-5, orthant
                                rows and a general sparse H (off-diagonal entries), seeded
  socp_infeasible.json          a second-order cone and an orthant row that cannot both hold
  socp_unbounded.json           an LP over a second-order cone that does not bound the objective

expected.json holds, per file, what gcd-solve reported when the problem was made (status, iterations,
objective, residual) and, for the random conic QPs, CVXOPT's objective (coneqp at 1e-10) as the independent
reference. --expected-only keeps the problem files and refreshes expected.json from the current gcd-solve
(after a deliberate change of the solver's iterates; the test then replays the new numbers).
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile

import numpy

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", "..", "..", ".."))


# ---- problems exported by the engine from real YADE scenes

def exportedStep(O, engine, directory, name):
    """O.step() with the engine exporting the step's program; moves the first solve's file to `name`."""
    with tempfile.TemporaryDirectory() as tmp:
        engine.exportProblem = tmp
        O.step()
        engine.exportProblem = ""
        first = os.path.join(tmp, "step-%d.json" % (O.iter - 1))
        os.replace(first, os.path.join(directory, name))


def releasedColumn(steps, taken, **engineSettings):
    """The 1,500-disc column of examples/column_collapse.py (a = 1.42, mu = 0.5, seed 1), released and collapsed
    to t-bar = 4 in `steps` steps by a gcd engine with `engineSettings`, after `taken` of them: (O, engine)."""
    import yade
    import gcd
    from gcd import collapse
    O = yade.wrapper.Omega()
    column = collapse.buildColumn(O, particles=1500, aspect=1.42, mu=0.5, seed=1, verbose=False)
    g = 9.81
    tscale = math.sqrt(column.height(O) / g)
    O.bodies.erase(column.gate)
    engine = gcd.ContactDynamicsEngine(gravity=(0, -g, 0), theta=1.0, **engineSettings)
    O.engines = [engine]
    O.dt = 4.0 * tscale / steps
    for _ in range(taken):
        O.step()
    return O, engine


def makeColumn(directory):
    O, engine = releasedColumn(100, 10, label="gcdColumn")
    exportedStep(O, engine, directory, "column_1500_step10.json")


def makeColumnJam(directory):
    # Every step taken whole (no splitting, almost solved steps accepted), the springs as set.
    O, engine = releasedColumn(100, 14, label="gcdColumnJam", dilation=0.0, releaseJams=0, maxSplits=0,
                               splitAlmostSolved=0)
    with tempfile.TemporaryDirectory() as tmp:
        engine.exportProblem = tmp
        try:  # it stalls, and the step is not taken
            O.step()
        except RuntimeError:
            pass
        os.replace(os.path.join(tmp, "step-14.json"), os.path.join(directory, "column_1500_coulomb_jam.json"))


def makeBiaxial(directory):
    import yade
    import gcd
    from gcd import biaxial
    O = yade.wrapper.Omega()
    spec = biaxial.buildSpecimen(O, particles=500, verbose=False)
    O.materials[spec.material].frictionAngle = math.atan(math.tan(math.radians(30.0)))
    O.saveTmp("gcdProblems")
    for dilation, name in ((-1.0, "biaxial_500_static.json"), (0.01, "biaxial_500_nu001.json")):
        O.loadTmp("gcdProblems")
        steps, strain, sigma3 = 150, 0.15, 125.0
        engine = gcd.ContactDynamicsEngine(static=True, dilation=dilation, label="gcdBiaxial")
        O.engines = [engine]
        O.dt = 1.0
        H0 = spec.height(O)
        O.bodies[spec.top].state.blockedDOFs = "xyzXYZ"
        O.bodies[spec.top].state.vel = (0, -strain * H0 / steps, 0)
        O.forces.setPermF(spec.top, (0, 0, 0))
        for k in range(5):
            gcd.setPlatenForce(O, spec.right, -sigma3 * spec.height(O))
            if k < 4:
                O.step()
            else:
                exportedStep(O, O.engines[0], directory, name)


def makeSpheres(directory):
    import yade
    from yade import utils
    import gcd
    O = yade.wrapper.Omega()
    m = O.materials.append(yade.wrapper.FrictMat(young=1e7, poisson=0.3, frictionAngle=math.atan(0.5),
                                                 density=2600.0))
    width = 8.0e-3
    for x, y, z, r in gcd.depositSpheres(300, 0.4e-3, 0.6e-3, width, width, seed=5):
        O.bodies.append(utils.sphere((x, y, z), r, material=m))
    O.bodies.append(utils.wall(0.0, axis=2, sense=1, material=m))
    O.bodies.append(utils.wall(0.0, axis=0, sense=1, material=m))
    engine = gcd.ContactDynamicsEngine(gravity=(0, 0, -9.81), dilation=0.0, rollingResistance=0.1,
                                       label="gcdSpheres")
    O.engines = [engine]
    O.dt = 2e-3
    for _ in range(4):
        O.step()
    exportedStep(O, engine, directory, "spheres_300_coulomb_rolling.json")


# ---- random conic QPs (numpy, seeded)

class Conic:
    """A conic QP in the stored format: minimise 1/2 y'Hy - f'y subject to g - A y in K."""

    def __init__(self, n):
        self.n = n
        self.H = []   # (row, col, val), row <= col
        self.f = numpy.zeros(n)
        self.A = []   # (row, col, val)
        self.g = []
        self.cones = []

    def add(self, kind, rows, g):
        """rows: list of {col: val} dicts, one per row of the cone; g: right-hand sides."""
        m0 = len(self.g)
        for r, row in enumerate(rows):
            for c, v in row.items():
                self.A.append((m0 + r, c, v))
        self.g.extend(float(x) for x in g)
        self.cones.append({"kind": kind, "size": len(rows)})

    def toJson(self, tolerance=1e-8):
        def triplets(t, m=None):
            d = {"rows": [int(x[0]) for x in t], "cols": [int(x[1]) for x in t], "vals": [float(x[2]) for x in t]}
            if m is not None:
                d["m"] = m
            return d
        return {"n": self.n, "H": triplets(self.H), "f": [float(x) for x in self.f],
                "A": triplets(self.A, len(self.g)), "g": self.g, "cones": self.cones, "tolerance": tolerance}


def randomConic(seed, n=40, cones=60):
    rnd = numpy.random.RandomState(seed)
    pb = Conic(n)
    # H = B'B + diag: PSD with off-diagonal entries.
    Hd = numpy.diag(0.2 + rnd.rand(n))
    B = numpy.zeros((n // 2, n))
    for i in range(n // 2):
        cols = rnd.choice(n, 2, replace=False)
        B[i, cols] = rnd.randn(2)
    Hd += B.T @ B
    for i in range(n):
        for j in range(i, n):
            if Hd[i, j] != 0.0:
                pb.H.append((i, j, Hd[i, j]))
    pb.f = 3.0 * rnd.randn(n)
    for _ in range(cones):
        kind = "soc" if rnd.rand() < 0.75 else "orthant"
        size = int(rnd.choice([2, 3, 3, 3, 4, 5])) if kind == "soc" else int(rnd.choice([1, 2]))
        cols = rnd.choice(n, int(rnd.randint(3, 7)), replace=False)
        rows = [{int(c): float(rnd.randn()) for c in cols} for _ in range(size)]
        g = rnd.rand(size) - 0.5
        if kind == "soc":
            g[0] = numpy.linalg.norm(g[1:]) + 0.05 + rnd.rand()  # y = 0 strictly feasible
        else:
            g = 0.05 + rnd.rand(size)
        pb.add(kind, rows, g)
    return pb


def infeasibleConic():
    pb = Conic(2)
    pb.H = [(0, 0, 1.0), (1, 1, 1.0)]
    pb.add("soc", [{0: 1.0}, {1: -1.0}, {}], [1.0, 0.0, 0.0])  # (1 - y0, y1, 0) in K: y0 <= 1 - |y1|
    pb.add("orthant", [{0: -1.0}], [-2.0])                     # y0 - 2 >= 0
    return pb


def unboundedConic():
    pb = Conic(2)
    pb.f = numpy.array([1.0, 0.0])                              # minimise -y0
    pb.add("soc", [{0: -1.0}, {0: -1.0}, {1: 1.0}], [1.0, 0.0, 0.0])  # (1 + y0, y0, -y1) in K
    pb.add("orthant", [{1: 1.0}, {1: -1.0}], [1.0, 1.0])          # |y1| <= 1
    return pb


def cvxoptSolution(pb, tolerance=1e-10):
    """CVXOPT coneqp on the same problem (its orthant rows first): (y, z in our row order, objective)."""
    from cvxopt import matrix, spmatrix, solvers
    solvers.options.update({"show_progress": False, "abstol": tolerance, "reltol": tolerance,
                            "feastol": tolerance, "maxiters": 200})
    start = numpy.cumsum([0] + [c["size"] for c in pb.cones])
    order = [r for k, c in enumerate(pb.cones) if c["kind"] == "orthant" for r in range(start[k], start[k + 1])]
    order += [r for k, c in enumerate(pb.cones) if c["kind"] == "soc" for r in range(start[k], start[k + 1])]
    where = {r: i for i, r in enumerate(order)}
    m = len(pb.g)
    H = numpy.zeros((pb.n, pb.n))
    for i, j, v in pb.H:
        H[i, j] += v
        if i != j:
            H[j, i] += v
    G = spmatrix([v for _, _, v in pb.A], [where[r] for r, _, _ in pb.A], [c for _, c, _ in pb.A], (m, pb.n))
    h = matrix([pb.g[r] for r in order])
    dims = {"l": sum(c["size"] for c in pb.cones if c["kind"] == "orthant"),
            "q": [c["size"] for c in pb.cones if c["kind"] == "soc"], "s": []}
    sol = solvers.coneqp(matrix(H), matrix(-pb.f), G, h, dims)
    if sol["status"] != "optimal":
        raise RuntimeError("CVXOPT: %s" % sol["status"])
    y = numpy.array(sol["x"]).ravel()
    z = numpy.empty(m)
    z[order] = numpy.array(sol["z"]).ravel()
    return y, z, 0.5 * y @ H @ y - pb.f @ y


def makeConics(directory, references):
    for k, seed in enumerate((11, 12, 13), start=1):
        pb = randomConic(seed)
        name = "socp_random_%d.json" % k
        with open(os.path.join(directory, name), "w") as f:
            json.dump(pb.toJson(), f)
        references[name] = {"objective_reference": cvxoptSolution(pb)[2], "reference": "cvxopt coneqp 1e-10"}
    for name, pb in (("socp_infeasible.json", infeasibleConic()), ("socp_unbounded.json", unboundedConic())):
        with open(os.path.join(directory, name), "w") as f:
            json.dump(pb.toJson(), f)


def solve(gcdSolve, path):
    out = subprocess.run([gcdSolve, path], capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError("%s %s: %s" % (gcdSolve, path, out.stderr.strip()))
    return json.loads(out.stdout)


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--gcd-solve", default=os.path.join(ROOT, "build", "bench", "gcd-solve"))
    p.add_argument("--only", nargs="*", choices=("column", "columnjam", "biaxial", "spheres", "conic"),
                   default=None)
    p.add_argument("--expected-only", action="store_true")
    args = p.parse_args(argv)
    expectedPath = os.path.join(HERE, "expected.json")
    expected = json.load(open(expectedPath)) if os.path.exists(expectedPath) else {}
    references = {k: {r: v[r] for r in ("objective_reference", "reference") if r in v} for k, v in expected.items()}
    if not args.expected_only:
        only = args.only or ("column", "columnjam", "biaxial", "spheres", "conic")
        if "column" in only:
            makeColumn(HERE)
        if "columnjam" in only:
            makeColumnJam(HERE)
        if "biaxial" in only:
            makeBiaxial(HERE)
        if "spheres" in only:
            makeSpheres(HERE)
        if "conic" in only:
            makeConics(HERE, references)
    for name in sorted(f for f in os.listdir(HERE) if f.endswith(".json") and f != "expected.json"):
        r = solve(args.gcd_solve, os.path.join(HERE, name))
        entry = {k: r[k] for k in ("status", "iterations", "objective", "residual", "stalled")}
        entry.update(references.get(name, {}))
        expected[name] = entry
        print(name, json.dumps(entry), flush=True)
    with open(expectedPath, "w") as f:
        json.dump(expected, f, indent=1, sort_keys=True)
        f.write("\n")


if __name__ == "__main__":
    main(sys.argv[1:])
