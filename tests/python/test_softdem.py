"""gcd.softdem: one scene, either engine."""
import math

import pytest

import yade
from yade import utils, wrapper

from gcd import softdem

from scenes import disc, material


def drop(O, engine, **kw):
    m = material(O, friction=0.5, density=2600.0)
    a = disc(O, (0.0, 0.02), 0.001, m)
    O.bodies.append(utils.wall(0.0, axis=1, sense=1, material=m))
    dt = softdem.useEngine(O, engine, gravity=(0, -9.81, 0), **kw)
    return a, dt


def test_soft_engines_are_yades_standard_set(O):
    a, dt = drop(O, "soft", young=1e7)
    names = [type(e).__name__ for e in O.engines]
    assert names == ["ForceResetter", "InsertionSortCollider", "InteractionLoop", "NewtonIntegrator"]
    assert dt == pytest.approx(0.5 * utils.PWaveTimeStep())
    assert all(m.young == 1e7 for m in O.materials)
    assert O.engines[3].gravity[1] == -9.81


def test_both_engines_integrate_the_same_free_fall(O):
    # 50 ms of free fall from 20 mm (contact would come at 62 ms): YADE's leapfrog within its start-up error
    # g dt t / 2 of the exact parabola, gcd's theta = 1 step exactly on its discrete solution
    # x0 - g dt^2 n (n + 1) / 2.
    a, dt = drop(O, "soft", young=1e7)
    n = int(round(0.05 / dt))
    O.run(n, True)
    t = n * dt
    assert O.bodies[a].state.pos[1] == pytest.approx(0.02 - 0.5 * 9.81 * t * t, abs=9.81 * dt * t)
    O.reset()
    a, dt = drop(O, "gcd", dt=0.005)
    O.run(10, True)
    assert O.bodies[a].state.pos[1] == pytest.approx(0.02 - 9.81 * 0.005 ** 2 * 10 * 11 / 2, abs=1e-12)
    assert O.bodies[a].state.vel[1] == pytest.approx(-9.81 * 0.05, rel=1e-12)


def test_bad_engine_name_is_rejected(O):
    with pytest.raises(ValueError, match="engine = 'newton'"):
        softdem.useEngine(O, "newton")
    with pytest.raises(ValueError, match="give dt"):
        softdem.useEngine(O, "gcd")
