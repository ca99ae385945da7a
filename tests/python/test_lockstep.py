"""bench/lockstep.py: engines measured on the same scenes must each behave as in a run of their own."""
import math
import os
import sys

import yade.wrapper

import gcd
from gcd import collapse

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "bench"))
import lockstep  # noqa: E402

PARTICLES, STEPS, SEED = 200, 6, 2


def plainRun(config):
    """The same column, one engine alone for STEPS steps: its final positions and its iterations."""
    O = yade.wrapper.Omega()
    column = collapse.buildColumn(O, particles=PARTICLES, aspect=1.42, mu=0.5, seed=SEED, verbose=False)
    O.bodies.erase(column.gate)
    O.dt = 4.0 * math.sqrt(column.height(O) / lockstep.G) / STEPS
    O.engines = [gcd.ContactDynamicsEngine(gravity=(0, -lockstep.G, 0), label="plain", **config)]
    for _ in range(STEPS):
        O.step()
    ids = [b.id for b in O.bodies if b.dynamic]
    return [tuple(O.bodies[i].state.pos) for i in ids], sum(r["iterations"] for r in gcd.stepLog("plain"))


def test_the_first_engine_of_a_lockstep_follows_its_own_run_springs_included(O):
    # Coulomb friction first (its tangential springs remember its own last answer), the associated rule
    # measured on its scenes: the Coulomb engine's run must be the plain Coulomb run step for step. (With the
    # engine's session dropped whenever O.iter jumps, as it does between two engines, its springs started
    # relaxed at every step and the run went elsewhere.)
    configs = [{"dilation": 0.0}, {"dilation": -1.0}]
    totals, final = lockstep.lockstep(PARTICLES, STEPS, SEED, configs)
    alone, iterations = plainRun(configs[0])
    assert totals[0]["steps"] == totals[1]["steps"] == STEPS
    assert totals[0]["failed"] == totals[1]["failed"] == 0
    assert totals[0]["iterations"] == iterations
    assert max(max(abs(a - b) for a, b in zip(p, q)) for p, q in zip(final, alone)) == 0.0
    assert totals[1]["iterations"] > 0 and totals[1]["seconds"] > 0.0


def test_a_second_lockstep_in_the_same_process_starts_afresh(O):
    # bench/lockstep.py measures several run lengths in one process with the same engine labels: each run must
    # begin with new sessions, not continue the last run's (its springs hold the end of another run's scene).
    configs = [{"dilation": 0.0}, {"dilation": -1.0}]
    lockstep.lockstep(PARTICLES, STEPS + 2, SEED, configs)
    totals, final = lockstep.lockstep(PARTICLES, STEPS, SEED, configs)
    alone, iterations = plainRun(configs[0])
    assert totals[0]["failed"] == 0
    assert totals[0]["iterations"] == iterations
    assert max(max(abs(a - b) for a, b in zip(p, q)) for p, q in zip(final, alone)) == 0.0
