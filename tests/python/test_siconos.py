"""gcd's frictional contact step (nu = 0: Coulomb friction without dilation, paper 4) against an independent
solver of the same discrete problem: Siconos' frictional-contact solvers (Debian's python3-siconos) set up
from the scene's geometry — fc2d NSGS for discs (siconos_reference.py), with rolling resistance its rolling
fc2d NSGS, and fc3d NSGS for spheres (siconos_reference_3d.py).

With theta = 1 one gcd step is the Moreau-Jean step the reference solves: M (v - v0) = dt f_ext + impulses,
Signorini on the new gap g0 + dt u_N >= 0 and Coulomb's law on the slip rate. Both problems use the contact
pairs of gcd's potential-contact set (open ones included, with their gaps). gcd runs at a tolerance of
1e-13: its complementarity measure is relative to the largest force over a mean radius, and a contact of
this stiff system (m / dt^2 = 1e4 N/m) moves its force by 1e-5 p per 1e-9 m of gap, so 1e-10 would agree to
only ~1e-5 (measured); at 1e-13 the two agree to ~5e-10.
"""
import math

import pytest
import yade
from yade import utils

import gcd
from scenes import disc, material, sphere
import siconos_reference as ref
import siconos_reference_3d as ref3d

G = 9.81
DT = 0.01
R = 0.5
THICKNESS = 1.0


def pyramid(O, rows, mu, spacing=0.01):
    """Discs of radius R stacked in `rows` rows (the base with `rows` discs, gaps of `spacing` R between the
    discs of a row, each upper disc resting on two below) on a floor with the grains' friction."""
    mat = material(O, friction=math.atan(mu), density=1.0 / (math.pi * R * R))  # 1 kg per metre of thickness
    pitch = 2 * R * (1 + spacing / 2)
    rise = math.sqrt((2 * R) ** 2 - (pitch / 2) ** 2)
    ids = []
    for row in range(rows):
        for k in range(rows - row):
            x = (k + row / 2) * pitch
            ids.append(disc(O, (x, R + row * rise), R, mat, thickness=THICKNESS))
    O.bodies.append(utils.wall(0.0, axis=1, sense=1, material=mat))
    return ids


def referenceStep(O, ids, contacts, mu):
    """The Siconos solution from the current state, for gcd's contact pairs."""
    index = {b: i for i, b in enumerate(ids)}
    discs = []
    for b in ids:
        s = O.bodies[b].state
        discs.append(dict(pos=(s.pos[0], s.pos[1]), radius=O.bodies[b].shape.radius, mass=s.mass,
                          inertia=s.inertia[2], vel=(s.vel[0], s.vel[1]), angvel=s.angVel[2]))
    walls = [dict(point=(0.0, 0.0), normal=(0.0, 1.0))]
    pairs = [(index[c["ids"][0]], ("wall", 0)) if c["wall"] else (index[c["ids"][0]], index[c["ids"][1]])
             for c in contacts]
    return ref.solve_step(discs, walls, pairs, DT, (0.0, -G), mu, tol=1e-13, max_residual=1e-9)


def gcdStep(O, ids, mu, **engine):
    """One gcd step; returns the initial state's reference solution too (same contact pairs)."""
    before = [(tuple(O.bodies[b].state.pos), tuple(O.bodies[b].state.vel), tuple(O.bodies[b].state.angVel))
              for b in ids]
    # Siconos solves the rigid problem: no tangential spring (the engine's default for nu < mu).
    O.engines = [gcd.ContactDynamicsEngine(gravity=(0, -G, 0), tolerance=1e-13, acceptableTolerance=1e-12,
                                           tangentialCompliance=0.0, **engine)]
    O.dt = DT
    # The reference needs gcd's contact set: take it from a step, then restore the state and step again.
    O.step()
    contacts = gcd.contacts()
    for b, (pos, vel, ang) in zip(ids, before):
        O.bodies[b].state.pos, O.bodies[b].state.vel, O.bodies[b].state.angVel = pos, vel, ang
    expected = referenceStep(O, ids, contacts, mu)
    O.step()
    return gcd.contacts(), expected


def compare(O, ids, contacts, expected):
    pMax = max(c["p"] for c in expected["contacts"])
    for c, e in zip(contacts, expected["contacts"]):
        assert c["p"] == pytest.approx(e["p"], abs=1e-8 * pMax), (c["ids"], c["p"], e["p"])
        assert c["q"] == pytest.approx(e["q"], abs=1e-8 * pMax), (c["ids"], c["q"], e["q"])
    for k, b in enumerate(ids):
        s = O.bodies[b].state
        v = (s.vel[0], s.vel[1], s.angVel[2] * R)
        for a, e in zip(v, expected["vel"][k] * (1.0, 1.0, R)):
            assert a == pytest.approx(e, abs=1e-8 * G * DT), (b, v, expected["vel"][k])


def coulombSteps(O, rows, mu, steps):
    """`steps` gcd steps (nu = 0) of a pyramid, each compared with Siconos from the same state; yields the
    step's contacts."""
    ids = pyramid(O, rows, mu)
    for _ in range(steps):
        contacts, expected = gcdStep(O, ids, mu, dilation=0.0)
        compare(O, ids, contacts, expected)
        yield contacts


def test_pile_at_rest_matches_siconos(O):
    # Three discs, the base two 0.01 R apart: statically determinate (ground p = 1.5 m g each), held by
    # friction, at rest. gcd (nu = 0) and Siconos NSGS give the same forces and no motion, step after step.
    for contacts in coulombSteps(O, 2, 0.5, 3):
        ground = sorted(c["p"] for c in contacts if c["wall"])
        assert ground == pytest.approx([1.5 * G, 1.5 * G], rel=1e-6)
        assert max(abs(x) for b in O.bodies for x in b.state.vel) < 1e-8


def test_collapsing_pile_matches_siconos(O):
    # Six discs (3-2-1) with mu = 0.3: the pile spreads, its contacts slide and the solution is unique
    # (Lemke and NSGS agree). Three steps, each compared from gcd's state.
    for contacts in coulombSteps(O, 3, 0.3, 3):
        sliding = [c for c in contacts if c["state"] == "sliding" and abs(c["slip"]) > 1e-6]
        assert sliding, "the test must exercise sliding contacts"
        for c in sliding:
            assert abs(c["gap"] - c["closing"]) < 1e-10  # no dilation: the new gap is zero under load
    assert max(abs(b.state.vel[0]) for b in O.bodies) > 1e-3  # it moves


def test_associated_rule_differs_from_coulomb(O):
    # The same collapsing pile with the associated rule: sliding contacts dilate by mu |slip| (paper 3.2),
    # which the Coulomb reference does not do; its forces differ measurably.
    mu = 0.3
    ids = pyramid(O, 3, mu)
    contacts, expected = gcdStep(O, ids, mu)
    dilating = [c for c in contacts if c["state"] == "sliding" and abs(c["slip"]) > 1e-6]
    assert dilating
    for c in dilating:
        assert c["closing"] == pytest.approx(-mu * abs(c["slip"]), abs=1e-9)
    diff = max(abs(c["p"] - e["p"]) for c, e in zip(contacts, expected["contacts"]))
    assert diff > 1e-3 * max(e["p"] for e in expected["contacts"])


# --- 3D: spheres against Siconos' fc3d (siconos_reference_3d.py) -------------------------------------------

def tetrahedralPile(O, mu):
    """Three spheres of unequal radii on a floor, apart from each other, and a fourth resting on all three
    (its centre at the distances r + r_i from theirs): every contact's plane is oblique to the axes."""
    mat = material(O, friction=math.atan(mu), density=1000.0)
    base = [((0.0, 0.0), 0.5), ((1.06, 0.05), 0.45), ((0.5, 0.93), 0.55)]
    ids = [sphere(O, (x, y, r), r, mat) for (x, y), r in base]
    top, centre = 0.5, [0.5, 0.4, 1.3]
    for _ in range(30):  # Newton on |x - c_i| = top + r_i
        rows = []
        for (x, y), r in base:
            d = [centre[0] - x, centre[1] - y, centre[2] - r]
            rows.append((d, math.sqrt(sum(v * v for v in d)), top + r))
        jac = yade.Matrix3(*[v / norm for d, norm, _ in rows for v in d])
        centre = list(yade.Vector3(*centre) - jac.inverse() * yade.Vector3(*[norm - want for _, norm, want in rows]))
    ids.append(sphere(O, tuple(centre), top, mat))
    O.bodies.append(utils.wall(0.0, axis=2, sense=1, material=mat))
    return ids


def compareSpherePile(O, ids, engine, mu, check, rolling_limit=None, dt=DT):
    """Three gcd steps of the pile, each compared with Siconos (fc3d, or rolling fc3d with rolling_limit(a, b)
    the limit [m] of a contact of spheres a, b; b None for the floor) from the same state; check(contacts,
    expected) is called after each."""
    index = {b: k for k, b in enumerate(ids)}
    for _ in range(3):
        before = [(O.bodies[b].state.pos, yade.Vector3(O.bodies[b].state.vel), yade.Vector3(O.bodies[b].state.angVel))
                  for b in ids]
        O.step()
        contacts = engine.contacts()
        pairs = [(index[c["ids"][0]], ("wall", 0)) if c["wall"] else (index[c["ids"][0]], index[c["ids"][1]])
                 for c in contacts]
        limits = None if rolling_limit is None else [
            rolling_limit(c["ids"][0], None if c["wall"] else c["ids"][1]) for c in contacts]
        for b, (pos, vel, ang) in zip(ids, before):
            O.bodies[b].state.pos, O.bodies[b].state.vel, O.bodies[b].state.angVel = pos, vel, ang
        spheres = [dict(pos=tuple(O.bodies[b].state.pos), radius=O.bodies[b].shape.radius, mass=O.bodies[b].state.mass,
                        inertia=tuple(O.bodies[b].state.inertia), vel=tuple(O.bodies[b].state.vel),
                        angvel=tuple(O.bodies[b].state.angVel)) for b in ids]
        expected = ref3d.solve_step(spheres, [dict(point=(0, 0, 0), normal=(0, 0, 1))], pairs, dt, (0, 0, -G), mu,
                                    tol=1e-14 if limits is None else 1e-12, max_residual=1e-10, rolling_limit=limits)
        O.step()
        log = gcd.stepLog()[-1]
        assert log["status"] == "solved" and log["substeps"] == 1  # one step, as the reference takes it
        assert log["flowRuleResidual"] < 1e-8
        pMax = max(e["p"] for e in expected["contacts"])
        for c, e in zip(engine.contacts(), expected["contacts"]):
            q = yade.Vector3(*c["q"])
            force = c["p"] * yade.Vector3(*c["normal"]) + (-q if c["wall"] else q)  # on the second body
            assert (force - yade.Vector3(*e["force"])).norm() < 5e-6 * pMax, (c["ids"], force, e["force"])
            # gcd's moment acts +m on b, -m on a floor's sphere
            moment = yade.Vector3(*c["m"]) * (-1 if c["wall"] else 1)
            assert (moment - yade.Vector3(*e["moment"])).norm() < 5e-6 * pMax * R, (c["ids"], moment, e["moment"])
        for k, b in enumerate(ids):
            s, r = O.bodies[b].state, O.bodies[b].shape.radius
            got = list(s.vel) + [w * r for w in s.angVel]
            want = list(expected["vel"][k][:3]) + [w * r for w in expected["vel"][k][3:]]
            assert max(abs(a - e) for a, e in zip(got, want)) < 1e-5 * G * dt, (b, got, want)
        check(engine.contacts(), expected)


def test_sliding_sphere_pile_matches_siconos_fc3d(O):
    # gcd's 3D Coulomb step (nu = 0: the force form with second-order cones) against Siconos' fc3d NSGS, step
    # after step from gcd's state: the top sphere slides on two of its supports in oblique directions, sticks
    # on the third, and the base spheres roll outwards on the floor. At gcd's tolerance 1e-10 the two agree to
    # ~1e-6 of the largest force; with the duality gap s'z alone in the complementarity measure (before the
    # second-order cones' Jordan vector part was added to it) they agreed only to ~4e-5, the square root.
    mu = 0.3
    ids = tetrahedralPile(O, mu)
    # 1e-10 of a radius (loadLengthFactor=0): in the loads' unit (0.1 m here) the force form's directions run
    # out of precision near 1e-8 of the step's motion, before 1e-10 of that unit.
    engine = gcd.ContactDynamicsEngine(gravity=(0, 0, -G), tolerance=1e-10, acceptableTolerance=1e-9,
                                       loadLengthFactor=0.0,
                                       tangentialCompliance=0.0, dilation=0.0)
    O.engines = [engine]
    O.dt = DT
    seen = []

    def check(contacts, expected):
        pMax = max(e["p"] for e in expected["contacts"])
        for c in contacts:
            if c["state"] == "sliding" and c["p"] > 1e-3 * pMax:
                slip = yade.Vector3(*c["slip"])
                assert abs(slip[0]) > 1e-3 * slip.norm() and abs(slip[1]) > 1e-3 * slip.norm()  # oblique
                seen.append(c["ids"])

    compareSpherePile(O, ids, engine, mu, check)
    assert len(seen) >= 4  # two sliding contacts on each of the later steps at least


def test_sliding_sphere_pile_with_a_short_step_matches_siconos_fc3d(O):
    # The same pile with Delta t = 1e-4 s, short against sqrt(r/g) (m r / dt^2 is 5e4 times a weight), in the
    # loads' length unit (loadLengthFactor's default): at gcd's 1e-9 its forces agree with Siconos' to ~1e-6 of
    # the largest force, its velocities to ~1e-6 g dt. With gaps in mean radii (loadLengthFactor = 0) they
    # were 9-15 % of the largest force off at 1e-9, 3.7 times it at the default 1e-6 (1e-4 now).
    mu = 0.3
    ids = tetrahedralPile(O, mu)
    engine = gcd.ContactDynamicsEngine(gravity=(0, 0, -G), tolerance=1e-9, acceptableTolerance=1e-8,
                                       tangentialCompliance=0.0, dilation=0.0)
    O.engines = [engine]
    O.dt = 1e-4
    compareSpherePile(O, ids, engine, mu, lambda contacts, expected: None, dt=O.dt)


def test_rolling_sphere_pile_matches_siconos_rolling_fc3d(O):
    # 3D rolling resistance (eta = 0.01: a moment in the tangent plane up to eta min(r_a, r_b) p, rigid-plastic,
    # no dilation; twisting free) with Coulomb friction against Siconos' rolling fc3d NSGS on the same pile:
    # its contacts roll at the moment's limit in oblique directions. Forces, moments and motion agree to ~1e-6
    # at gcd's 1e-10.
    mu, eta = 0.3, 0.01
    ids = tetrahedralPile(O, mu)
    # 1e-10 of a radius (loadLengthFactor=0): in the loads' unit (0.1 m here) the force form's directions run
    # out of precision near 1e-8 of the step's motion, before 1e-10 of that unit.
    engine = gcd.ContactDynamicsEngine(gravity=(0, 0, -G), tolerance=1e-10, acceptableTolerance=1e-9,
                                       loadLengthFactor=0.0,
                                       tangentialCompliance=0.0, dilation=0.0, rollingResistance=eta)
    O.engines = [engine]
    O.dt = DT
    radius = lambda b: O.bodies[b].shape.radius  # noqa: E731
    seen = []

    def check(contacts, expected):
        pMax = max(e["p"] for e in expected["contacts"])
        for c, e in zip(contacts, expected["contacts"]):
            limit = eta * (radius(c["ids"][0]) if c["wall"] else min(radius(c["ids"][0]), radius(c["ids"][1])))
            assert c["rollingLimit"] == pytest.approx(limit, rel=1e-12)
            moment = yade.Vector3(*e["moment"])
            if e["p"] > 1e-3 * pMax and moment.norm() > (1 - 1e-6) * limit * e["p"]:
                assert abs(moment[0]) > 1e-2 * moment.norm() and abs(moment[1]) > 1e-2 * moment.norm()
                seen.append(c["ids"])

    compareSpherePile(O, ids, engine, mu, check,
                      lambda a, b: eta * (radius(a) if b is None else min(radius(a), radius(b))))
    assert len(seen) >= 12  # every loaded contact of the three steps at its rolling limit


def test_rolling_resistance_pile_matches_siconos_rolling_fc2d(O):
    # Rolling resistance (eta = 0.03: a moment up to eta R p at every contact, rigid-plastic, no dilation from
    # rolling or, with nu = 0, from sliding) against Siconos' rolling fc2d NSGS on the collapsing 3-2-1 pile,
    # from gcd's state step after step: the same forces, moments and motion. Loaded contacts roll at the
    # moment's limit, the middle base disc's is held below it. (With eta = 0.1 the pile stands, and its
    # forces are statically indeterminate: gcd and Siconos then find different admissible sets.)
    mu, eta = 0.3, 0.03
    ids = pyramid(O, 3, mu)
    index = {b: k for k, b in enumerate(ids)}
    engine = gcd.ContactDynamicsEngine(gravity=(0, -G, 0), tolerance=1e-13, acceptableTolerance=1e-12,
                                       tangentialCompliance=0.0, dilation=0.0, rollingResistance=eta)
    O.engines = [engine]
    O.dt = DT
    rolling = held = 0
    for _ in range(3):
        before = [(tuple(O.bodies[b].state.pos), tuple(O.bodies[b].state.vel), tuple(O.bodies[b].state.angVel))
                  for b in ids]
        O.step()
        pairs = [(index[c["ids"][0]], ("wall", 0)) if c["wall"] else (index[c["ids"][0]], index[c["ids"][1]])
                 for c in engine.contacts()]
        for b, (pos, vel, ang) in zip(ids, before):
            O.bodies[b].state.pos, O.bodies[b].state.vel, O.bodies[b].state.angVel = pos, vel, ang
        discs = [dict(pos=(O.bodies[b].state.pos[0], O.bodies[b].state.pos[1]), radius=R, mass=O.bodies[b].state.mass,
                      inertia=O.bodies[b].state.inertia[2], vel=(O.bodies[b].state.vel[0], O.bodies[b].state.vel[1]),
                      angvel=O.bodies[b].state.angVel[2]) for b in ids]
        expected = ref.solve_step(discs, [dict(point=(0.0, 0.0), normal=(0.0, 1.0))], pairs, DT, (0.0, -G), mu,
                                  tol=1e-13, max_residual=1e-11, rolling_limit=eta * R)
        O.step()
        log = gcd.stepLog()[-1]
        assert log["status"] == "solved" and log["substeps"] == 1
        contacts = engine.contacts()
        pMax = max(e["p"] for e in expected["contacts"])
        for c, e in zip(contacts, expected["contacts"]):
            assert c["rollingLimit"] == pytest.approx(eta * R, rel=1e-12)
            # At 1e-13 gcd's answer is within ~1e-7 of the largest force (~5e-10 without moments).
            for key in ("p", "q"):
                assert c[key] == pytest.approx(e[key], abs=5e-7 * pMax), (c["ids"], key, c[key], e[key])
            assert c["m"] == pytest.approx(e["m"], abs=5e-7 * pMax * R), (c["ids"], c["m"], e["m"])
            if e["p"] > 1e-3 * pMax:
                atLimit = abs(e["m"]) > (1 - 1e-6) * eta * R * e["p"]
                rolling += atLimit and abs(e["u_R"]) > 1e-4
                held += not atLimit
        for k, b in enumerate(ids):
            s = O.bodies[b].state
            got = (s.vel[0], s.vel[1], s.angVel[2] * R)
            want = expected["vel"][k] * (1.0, 1.0, R)
            assert max(abs(a - w) for a, w in zip(got, want)) < 1e-6 * G * DT, (b, got, want)
    assert rolling >= 12 and held >= 3  # (24 and 3: eight contacts at the limit per step, one held)
