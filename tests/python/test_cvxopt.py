"""gcd's interior-point solver against CVXOPT's coneqp (an independent conic QP solver) on random conic QPs
with second-order cones of sizes 2-5, orthant rows and a general sparse H: the problems of
tests/pkg/solver/problems/make_problems.py at a few hundred cones, written in the stored format and solved by
build/bench/gcd-solve."""
import json
import os
import subprocess
import sys

import numpy
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "pkg", "solver", "problems"))
import make_problems  # noqa: E402

GCD_SOLVE = os.environ.get("GCD_SOLVE", os.path.join(HERE, "..", "..", "build", "bench", "gcd-solve"))


def gcdSolve(pb, tmp_path, name):
    path = tmp_path / (name + ".json")
    out = tmp_path / (name + ".solution.json")
    path.write_text(json.dumps(pb.toJson(tolerance=1e-9)))
    run = subprocess.run([GCD_SOLVE, str(path), "--write-solution", str(out)], capture_output=True, text=True,
                         check=True)
    return json.loads(run.stdout), json.loads(out.read_text())


@pytest.mark.parametrize("seed", [21, 22, 23, 24])
def test_random_socps_match_cvxopt(seed, tmp_path):
    pb = make_problems.randomConic(seed, n=150, cones=300)
    info, sol = gcdSolve(pb, tmp_path, "socp%d" % seed)
    assert info["status"] == "solved"
    assert info["iterations"] <= 25
    y, z, objective = make_problems.cvxoptSolution(pb)
    # Strictly convex: one minimiser, which both approach as the tolerance shrinks. The multipliers agree too
    # (non-degenerate here). y converges with the duality gap s'z only as its square root (a cone's s and z
    # may be orthogonal to within s'z while their directions are still off by its square root); gcd's
    # complementarity measure also bounds the vector part s_0 z_1 + z_0 s_1 of each cone's Jordan product,
    # which is linear in that angle: at 1e-9 the unknowns agree to 5e-7 (with s'z alone, 2e-5).
    assert numpy.abs(numpy.array(sol["y"]) - y).max() < 2e-6 * max(1.0, numpy.abs(y).max())
    assert info["objective"] == pytest.approx(objective, rel=1e-9, abs=1e-9)
    assert numpy.abs(numpy.array(sol["z"]) - z).max() < 5e-6 * max(1.0, numpy.abs(z).max())
    # Some cones carry a force, some do not: a real test of the active set.
    start = numpy.cumsum([0] + [c["size"] for c in pb.cones])
    loaded = sum(1 for k in range(len(pb.cones)) if z[start[k]] > 1e-6)
    assert 10 < loaded < len(pb.cones)
