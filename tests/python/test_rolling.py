"""Rolling resistance from YADE's own materials (CohFrictMat.etaRoll with momentRotationLaw), checked against
the analytic stopping distance and against YADE's soft rolling-resistance law on the same disc."""
import math
import warnings

import pytest

import yade
from yade import utils

import gcd

G = 9.81
R = 0.01
V0 = 0.3


def rolling_material(O, eta, moment_law=True):
    return O.materials.append(yade.wrapper.CohFrictMat(
        young=1e7, poisson=0.3, frictionAngle=math.atan(0.5), density=2600, etaRoll=eta,
        momentRotationLaw=moment_law, isCohesive=False, alphaKr=2.0))


def rolling_disc(O, mat):
    """A disc (blockedDOFs zXY) of radius R touching y = 0, rolling to +x at V0."""
    b = utils.sphere((0.0, R, 0.0), R, material=mat)
    b.state.blockedDOFs = "zXY"
    i = O.bodies.append(b)
    O.bodies[i].state.vel = (V0, 0, 0)
    O.bodies[i].state.angVel = (0, 0, -V0 / R)
    return i


def deceleration(state, eta):
    """eta g / (1 + J / (m r^2)): rolling without slip against the moment eta r p."""
    return eta * G / (1.0 + state.inertia[2] / (state.mass * R * R))


def test_disc_rolling_on_a_floor_stops_where_the_moment_limit_says(O):
    eta = 0.1
    m = rolling_material(O, eta)
    i = rolling_disc(O, m)
    O.bodies.append(utils.wall(0.0, axis=1, sense=1, material=rolling_material(O, 0.3)))  # min(0.1, 0.3)
    engine = gcd.ContactDynamicsEngine(gravity=(0, -G, 0), tolerance=1e-9)
    O.engines = [engine]
    st = O.bodies[i].state
    a = deceleration(st, eta)
    O.dt = 0.005
    O.step()
    c = engine.contacts()[0]
    assert c["rollingLimit"] == pytest.approx(eta * R)
    assert c["m"] == pytest.approx(-eta * R * st.mass * G, rel=1e-5)  # at its limit, against the rolling
    assert st.vel[0] == pytest.approx(V0 - a * O.dt, rel=1e-6)
    steps = int(1.5 * V0 / a / O.dt)
    O.run(steps, True)
    assert abs(st.vel[0]) < 1e-9 and abs(st.angVel[2]) < 1e-9 / R
    assert st.pos[1] == pytest.approx(R, abs=1e-9 * R)  # the moment does not lift the disc
    # theta = 1: v_k = V0 - k a dt, so the distance is V0^2 / (2a) - V0 dt / 2 up to one step's rounding
    exact = V0 * V0 / (2 * a)
    assert st.pos[0] == pytest.approx(exact - V0 * O.dt / 2, abs=a * O.dt * O.dt)


def large_rolling_disc(O, r, v0):
    """A disc of radius r, 1 kg and unit thickness (a sphere moving in the xy plane) on the floor y = 0,
    rolling at v0 along x; its state."""
    mat = O.materials.append(yade.wrapper.FrictMat(young=1e7, poisson=0.3, frictionAngle=math.atan(0.3),
                                                   density=1.0 / (math.pi * r * r)))
    b = utils.sphere((0.0, r, 0.0), r, material=mat)
    b.state.blockedDOFs = "zXY"
    st = O.bodies[O.bodies.append(b)].state
    st.mass, st.inertia = 1.0, (0.5 * r * r,) * 3
    st.vel, st.angVel = (v0, 0, 0), (0, 0, -v0 / r)
    O.bodies.append(utils.wall(0.0, axis=1, sense=1, material=mat))
    return st


def roll_short_steps(O, dt, steps, rel):
    """The large disc (R = 0.5 m, 1 kg) rolling at 1 m/s, eta = 0.03 from the engine, default tolerance, for
    `steps` steps of dt, each checked: the floor carries the weight (to rel), the moment is at its limit, the
    velocity drops by the moment's deceleration a dt per step (forces to 1e-4 m g), no slip, no lift-off, and
    no ShortStepWarning. Returns the disc's state and a."""
    r, eta, v0 = 0.5, 0.03, 1.0
    st = large_rolling_disc(O, r, v0)
    engine = gcd.ContactDynamicsEngine(gravity=(0, -G, 0), rollingResistance=eta)
    O.engines = [engine]
    O.dt = dt
    a = eta * G / 1.5
    with warnings.catch_warnings():
        warnings.simplefilter("error", gcd.ShortStepWarning)
        for k in range(1, steps + 1):
            O.step()
            c = engine.contacts()[0]
            assert gcd.stepLog()[-1]["status"] == "solved"
            assert c["p"] == pytest.approx(G, rel=rel)  # m g: the disc rests on the floor
            assert c["m"] == pytest.approx(-eta * r * c["p"], rel=rel)  # rolling at the moment's limit
            assert st.vel[0] == pytest.approx(v0 - k * a * dt, abs=1e-4 * G * dt * k)
            # no slip: per step below 1e-5 of the length unit 100 g dt^2
            assert st.angVel[2] * r == pytest.approx(-st.vel[0], abs=1e-3 * G * dt)
            assert st.pos[1] == pytest.approx(r, abs=1e-3 * G * dt * dt)  # no lift-off
    assert gcd.info()["forceResolution"] == pytest.approx(1e-6 * 100, rel=1e-9)
    return st, a


def test_disc_rolling_with_a_short_step_stops_where_the_moment_limit_says_at_the_default_tolerance(O):
    # dt = 1e-3 s: the inertial force scale m R / dt^2 is 5e4 times the disc's weight. The complementarity
    # weighs a contact's gap by its force against the grains' weights (ConicProblem::loadLevel); against the
    # largest entry of the step's load vector, which here is the disc's momentum, the steps' normal forces came
    # out up to 2.8 m g and the disc stopped 6 % too far. With gaps in mean radii its forces were good only to
    # tolerance R / (g dt^2) = 5 % of the weight (p = 0.965 m g, the disc floating 4e-7 m above the floor); in
    # the loads' unit (StepSettings::loadLengthFactor) to 1e-4.
    dt, v0 = 1e-3, 1.0
    st, a = roll_short_steps(O, dt, 10, 1e-4)
    with warnings.catch_warnings():
        warnings.simplefilter("error", gcd.ShortStepWarning)
        O.run(int(1.2 * v0 / a / dt), True)
    assert abs(st.vel[0]) < 1e-9
    exact = v0 * v0 / (2 * a) - v0 * dt / 2  # theta = 1, as in the test above
    assert st.pos[0] == pytest.approx(exact, rel=1e-4)
    assert max(r["flowRuleResidual"] for r in gcd.stepLog()) < 1e-5


def test_disc_rolling_with_a_very_short_step_keeps_its_weight_on_the_floor(O):
    # The same disc with a soft-DEM step (dt = 1e-5 s, m R / dt^2 = 5e8 m g). In mean radii the steps' normal
    # forces came out at 590 m g and it rolled 25 % too far; in the loads' unit they are the weight.
    roll_short_steps(O, 1e-5, 20, 1e-3)


def test_short_step_in_mean_radii_is_warned_about_once(O):
    # With the length unit held at the mean radius (loadLengthFactor=0) the same disc's forces are resolved
    # only to tolerance R / (g dt^2) = 5 % of its weight (p = 0.965 m g): the engine says so, once.
    r, dt = 0.5, 1e-3
    large_rolling_disc(O, r, 0.0)
    O.engines = [gcd.ContactDynamicsEngine(gravity=(0, -G, 0), rollingResistance=0.03, loadLengthFactor=0.0)]
    O.dt = dt
    with pytest.warns(gcd.ShortStepWarning, match=r"no better than 0.051 of the grains' weights") as caught:
        O.run(5, True)
    assert len([w for w in caught if issubclass(w.category, gcd.ShortStepWarning)]) == 1
    assert gcd.info()["forceResolution"] == pytest.approx(1e-6 * r / (G * dt * dt), rel=1e-9)


def test_soft_yade_rolling_law_stops_the_same_disc_at_the_same_distance(O):
    """YADE's Law2_ScGeom6D_CohFrictPhys_CohesionMoment (always_use_moment_law, on a Box: there is no 6D
    wall geometry) at E = 1e8 against gcd with a small step: the same stopping distance within 0.5 %."""
    eta = 0.1
    m = rolling_material(O, eta)
    O.materials[m].young = 1e8
    i = rolling_disc(O, m)
    O.bodies.append(utils.box((0, -0.05, 0), (5, 0.05, 0.05), fixed=True, material=m))
    O.engines = [
        yade.wrapper.ForceResetter(),
        yade.wrapper.InsertionSortCollider([yade.wrapper.Bo1_Sphere_Aabb(), yade.wrapper.Bo1_Box_Aabb()]),
        yade.wrapper.InteractionLoop(
            [yade.wrapper.Ig2_Sphere_Sphere_ScGeom6D(), yade.wrapper.Ig2_Box_Sphere_ScGeom6D()],
            [yade.wrapper.Ip2_CohFrictMat_CohFrictMat_CohFrictPhys()],
            [yade.wrapper.Law2_ScGeom6D_CohFrictPhys_CohesionMoment(always_use_moment_law=True,
                                                                   useIncrementalForm=True)]),
        yade.wrapper.NewtonIntegrator(gravity=(0, -G, 0), damping=0.0)]
    O.dt = 0.2 * utils.PWaveTimeStep()
    st = O.bodies[i].state
    a = deceleration(st, eta)
    O.run(int(1.3 * V0 / a / O.dt), True)
    soft = st.pos[0]
    assert abs(st.vel[0]) < 0.01 * V0  # at rest up to the elastic rolling spring's oscillation

    O.reset()
    m = rolling_material(O, eta)
    i = rolling_disc(O, m)
    O.bodies.append(utils.wall(0.0, axis=1, sense=1, material=m))
    O.engines = [gcd.ContactDynamicsEngine(gravity=(0, -G, 0))]
    O.dt = 0.001
    O.run(int(1.3 * V0 / a / O.dt), True)
    rigid = O.bodies[i].state.pos[0]
    assert rigid == pytest.approx(soft, rel=5e-3)
    assert soft == pytest.approx(V0 * V0 / (2 * a), rel=5e-3)


def test_disc_on_a_much_larger_fixed_sphere_rolls_as_on_a_floor(O):
    """A disc rolling on top of a fixed YADE sphere 10^5 times its size: free, it keeps its speed; with the
    moment limit it stops where the analytic distance says, as on a wall (the fixed sphere sets neither the
    step's units nor the contact search's; before, one step stopped the disc)."""
    big = 1e5 * R
    for eta in (0.0, 0.1):
        O.reset()
        m = rolling_material(O, eta)
        O.bodies.append(utils.sphere((0.0, -big, 0.0), big, material=m, fixed=True))
        i = rolling_disc(O, m)
        O.engines = [gcd.ContactDynamicsEngine(gravity=(0, -G, 0), tolerance=1e-9)]
        O.dt = 0.001
        st = O.bodies[i].state
        if eta == 0.0:
            O.run(20, True)
            assert st.vel[0] == pytest.approx(V0, rel=1e-3)
            assert st.angVel[2] * R == pytest.approx(-st.vel[0], rel=1e-6)
        else:
            a = deceleration(st, eta)
            O.run(int(1.3 * V0 / a / O.dt), True)
            assert abs(st.vel[0]) < 1e-6 * V0
            # over the distance rolled (6.4 cm) the large sphere's top slopes by less than 1e-4
            assert st.pos[0] == pytest.approx(V0 * V0 / (2 * a), rel=5e-3)


def test_materials_map_to_rolling_resistance_by_yades_rules_and_the_engine_overrides_them(O):
    free = rolling_disc(O, rolling_material(O, 0.1, moment_law=False))  # no momentRotationLaw: rolls freely
    O.bodies[free].state.pos = (0.0, R, 0)
    locked = rolling_disc(O, rolling_material(O, -1.0))  # etaRoll < 0: locked relative rolling
    O.bodies[locked].state.pos = (1.0, R, 0)
    plain = O.bodies.append(utils.sphere((2.0, R, 0.0), R, material=O.materials.append(
        yade.wrapper.FrictMat(young=1e7, poisson=0.3, frictionAngle=0.4, density=2600))))
    O.bodies[plain].state.blockedDOFs = "zXY"
    stiffless = rolling_disc(O, rolling_material(O, 0.1))  # alphaKr = 0: YADE's moment is zero
    O.bodies[stiffless].mat.alphaKr = 0.0
    O.bodies[stiffless].state.pos = (3.0, R, 0)
    held = rolling_disc(O, rolling_material(O, 0.1))
    O.bodies[held].state.pos = (4.0, R, 0)
    O.bodies.append(utils.wall(0.0, axis=1, sense=1, material=O.materials.append(
        yade.wrapper.CohFrictMat(frictionAngle=0.4, etaRoll=0.5, momentRotationLaw=True))))
    engine = gcd.ContactDynamicsEngine(gravity=(0, -G, 0))
    O.engines = [engine]
    O.dt = 0.005
    O.step()
    limits = {c["ids"][0]: c["rollingLimit"] for c in engine.contacts() if c["wall"]}
    assert limits[free] == 0.0 and limits[plain] == 0.0 and limits[stiffless] == 0.0
    assert limits[held] == pytest.approx(0.1 * R)  # min(0.1, the wall's 0.5) r
    assert limits[locked] == pytest.approx(100 * R)  # a locked side locks the contact (YADE: no limit)
    assert abs(O.bodies[locked].state.angVel[2]) < 1e-6 * abs(O.bodies[free].state.angVel[2])
    O.engines = [gcd.ContactDynamicsEngine(gravity=(0, -G, 0), rollingResistance=0.05)]
    O.step()
    limits = {c["ids"][0]: c["rollingLimit"] for c in gcd.contacts() if c["wall"]}
    assert all(v == pytest.approx(0.05 * R) for v in limits.values())
    with pytest.raises(Exception, match=r"rollingResistance = 200.*\[0, 100\]"):
        gcd.ContactDynamicsEngine(rollingResistance=200.0)


def test_3d_sphere_rolling_obliquely_stops_where_the_moment_limit_says(O):
    """A 3D sphere (CohFrictMat etaRoll) rolling across a floor at V0 along an oblique direction decelerates
    by eta g / (1 + J/(m r^2)) = eta g / 1.4 and stops at the analytic distance, straight along its
    direction, without lifting; with the engine's rollingResistance=0 the same sphere rolls on."""
    eta = 0.1
    u = (0.6, 0.8, 0.0)
    s = O.bodies.append(utils.sphere((0, 0, R), R, material=rolling_material(O, eta)))
    O.bodies.append(utils.wall(0.0, axis=2, sense=1, material=rolling_material(O, 0.3)))  # min(0.1, 0.3)
    st = O.bodies[s].state
    st.vel = (V0 * u[0], V0 * u[1], 0)
    st.angVel = (-V0 * u[1] / R, V0 * u[0] / R, 0)  # e_z x v / r: rolling without slip
    # 3e-9: at 1e-9, measured against the sphere's weight (the complementarity's force level), a few steps
    # stop just short of the tolerance and are taken in halves, which changes the discrete distance.
    engine = gcd.ContactDynamicsEngine(gravity=(0, 0, -G), tolerance=3e-9)
    O.engines = [engine]
    O.dt = 0.005
    O.step()
    c = engine.contacts()[0]
    assert c["rollingLimit"] == pytest.approx(eta * R)
    m = yade.Vector3(*c["m"])
    assert m.norm() == pytest.approx(eta * R * st.mass * G, rel=1e-5)  # at its limit
    assert m.dot(yade.Vector3(*c["rolling"])) > 0  # -m on the sphere opposes its rolling
    a = eta * G / 1.4
    assert st.vel.norm() == pytest.approx(V0 - a * O.dt, rel=1e-6)
    O.run(int(1.5 * V0 / a / O.dt), True)
    assert st.vel.norm() < 1e-9 and st.angVel.norm() < 1e-9 / R
    assert st.pos[2] == pytest.approx(R, abs=1e-9 * R)
    exact = V0 * V0 / (2 * a) - V0 * O.dt / 2
    assert st.pos[0] * u[0] + st.pos[1] * u[1] == pytest.approx(exact, abs=a * O.dt * O.dt)
    assert abs(st.pos[0] * u[1] - st.pos[1] * u[0]) < 1e-9
    st.vel = (V0 * u[0], V0 * u[1], 0)
    st.angVel = (-V0 * u[1] / R, V0 * u[0] / R, 0)
    O.engines = [gcd.ContactDynamicsEngine(gravity=(0, 0, -G), rollingResistance=0.0, tolerance=1e-9)]
    O.step()
    assert O.bodies[s].state.vel.norm() == pytest.approx(V0, rel=1e-8)