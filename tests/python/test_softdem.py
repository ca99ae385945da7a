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


def test_restitution_follows_theta_down_to_the_smallest_the_viscoelastic_law_takes():
    assert softdem.restitutionOf(0.5) == pytest.approx(1.0)
    assert softdem.restitutionOf(2.0 / 3.0) == pytest.approx(0.5)
    assert softdem.restitutionOf(1.0) == softdem.MIN_RESTITUTION == 0.01


def test_viscoelastic_law_gets_its_own_materials_and_a_smaller_step(O):
    a, dt = drop(O, "soft", young=1e7, law="viscoelastic", restitution=0.1)
    assert {type(m).__name__ for m in (b.mat for b in O.bodies)} == {"ViscElMat"}
    assert O.bodies[a].mat.en == 0.1 and O.bodies[a].mat.et == 0.1
    assert O.bodies[a].mat.frictionAngle == pytest.approx(0.5) and O.bodies[a].mat.young == 1e7
    assert dt == pytest.approx(0.3 * utils.PWaveTimeStep())
    # the disc lands and rebounds with about its restitution (the spring-dashpot's exact value for a
    # linear contact; YADE's cut-off of attractive viscous force makes it a little larger)
    impact, rebound = 0.0, 0.0
    for _ in range(int(0.08 / dt / 100)):
        O.run(100, True)
        v = O.bodies[a].state.vel[1]
        impact, rebound = min(impact, v), max(rebound, v)
    assert impact == pytest.approx(-math.sqrt(2 * 9.81 * 0.019), rel=0.02)
    assert 0.1 < rebound / -impact < 0.2  # measured 0.15 (0.1 for an ideal linear spring-dashpot)
    O.reset()
    with pytest.raises(ValueError, match=r"restitution = 0.001 is outside its allowed range \[0.01, 1\]"):
        drop(O, "soft", law="viscoelastic", restitution=0.001)


def test_rolling_law_uses_boxes_for_walls_and_carries_the_weight(O):
    m = material(O, friction=0.5, density=2600.0)
    smooth = material(O, friction=0.0, density=2600.0)
    a = disc(O, (0.0, 0.001), 0.001, m)
    O.bodies.append(utils.wall(0.0, axis=1, sense=1, material=m))
    O.bodies.append(utils.wall(-0.001, axis=0, sense=1, material=smooth))
    softdem.useEngine(O, "soft", gravity=(0, -9.81, 0), young=1e7, law="rolling", eta=0.3)
    boxes = [b for b in O.bodies if type(b.shape).__name__ == "Box"]
    assert len(boxes) == 2 and not any(type(b.shape).__name__ == "Wall" for b in O.bodies)
    floor = [b for b in boxes if b.mat.frictionAngle > 0][0]
    assert floor.state.pos[1] + floor.shape.extents[1] == pytest.approx(0.0, abs=1e-15)  # the wall's plane
    assert O.bodies[a].mat.etaRoll == 0.3 and O.bodies[a].mat.momentRotationLaw
    assert not [b for b in boxes if b.mat.frictionAngle == 0][0].mat.momentRotationLaw  # smooth: no moment
    O.run(20000, True)
    assert abs(O.bodies[a].state.vel[1]) < 1e-3
    assert O.bodies[a].state.pos[1] == pytest.approx(0.001, abs=1e-5)
