"""gcd.ContactDynamicsEngine driving real YADE scenes."""
import json
import math
import os
import subprocess
import sys
import textwrap

import pytest

import yade
from yade import Vector3, utils

import gcd
from gcd import collapse, study

from scenes import disc, material, snapshot

HERE = os.path.dirname(os.path.abspath(__file__))


@pytest.mark.parametrize("theta", [0.5, 2.0 / 3.0, 1.0])
def test_head_on_collision_restitution_and_momentum(O, theta):
    m = material(O)
    a = disc(O, (-1.0, 0.0), 1.0, m, vel=(5.0, 0, 0))
    b = disc(O, (1.0, 0.0), 1.0, m, vel=(-5.0, 0, 0))
    O.engines = [gcd.ContactDynamicsEngine(theta=theta, tolerance=1e-10)]
    O.dt = 0.1
    O.step()
    va, vb = O.bodies[a].state.vel, O.bodies[b].state.vel
    mass = O.bodies[a].state.mass
    assert abs(mass * (va[0] + vb[0])) < 1e-9 * mass
    e = (1.0 - theta) / theta
    assert (va[0] - vb[0]) == pytest.approx(-e * 10.0, abs=1e-5)
    assert O.engines[0].status == "solved"
    assert O.iter == 1 and O.time == pytest.approx(0.1)


def test_stepping_inside_a_function_leaves_the_scripts_globals_alone(O):
    """YADE's PyRunner, by default (updateGlobals), copies the local variables of the function that steps the
    scene into the script's globals before its command runs: a helper such as collapse.buildColumn, which
    steps with a local `gravity = 9.81`, replaced a script's own global `gravity = (0, -9.81, 0)`. The gcd
    engine's command needs none of the caller's names, so it does not copy them."""
    import __main__

    def stepsInAFunction():
        gcdLeakProbe = "a local of the stepping function"  # noqa: F841 (what must not leak)
        m = material(O)
        disc(O, (0.0, 0.5), 0.5, m)
        O.bodies.append(utils.wall(0.0, axis=1, sense=1, material=m))
        O.engines = [gcd.ContactDynamicsEngine(gravity=(0, -9.81, 0))]
        O.dt = 0.01
        O.step()  # in the calling thread, where the caller's frame is the current one (O.run steps in its own)
        O.step()

    assert not hasattr(__main__, "gcdLeakProbe")
    stepsInAFunction()
    assert O.iter == 2 and O.engines[0].status == "solved"
    assert not hasattr(__main__, "gcdLeakProbe")


def test_disc_at_rest_on_floor_carries_its_weight(O):
    m = material(O, friction=0.4)
    a = disc(O, (0.2, 0.5), 0.5, m)
    O.bodies.append(utils.wall(0.0, axis=1, sense=1, material=m))
    engine = gcd.ContactDynamicsEngine(gravity=(0, -9.81, 0))
    O.engines = [engine]
    O.dt = 0.02
    O.run(10, True)
    weight = O.bodies[a].state.mass * 9.81
    cs = engine.contacts()
    assert len(cs) == 1 and cs[0]["wall"]
    assert cs[0]["p"] == pytest.approx(weight, rel=1e-6)
    assert abs(cs[0]["q"]) < 1e-6 * weight
    assert O.bodies[a].state.pos[1] == pytest.approx(0.5, abs=1e-7)
    assert O.bodies[a].state.pos[0] == pytest.approx(0.2, abs=1e-9)
    assert engine.info()["maxOverlap"] < 1e-6
    d = engine.info()  # the one contact's pattern is the previous step's: its analysis is reused
    assert d["symbolicReused"] and d["analyseSeconds"] == 0.0
    # At rest already: the solver's resting start (y = 0) is the answer, and no iteration is needed; the
    # least-squares start is still solved once.
    assert d["iterations"] == 0 and d["solves"] == 1 and d["substitutionSeconds"] > 0.0


def test_kinematic_bodies_push_discs(O):
    m = material(O, friction=0.0)
    target = disc(O, (0.0, 0.0), 0.5, m)
    pusher = O.bodies.append(utils.sphere((-1.2, 0.0, 0.0), 0.5, material=m, fixed=True))
    O.bodies[pusher].state.vel = (1.0, 0.0, 0.0)
    wall = O.bodies.append(utils.wall(-3.0, axis=0, sense=1, material=m))
    O.bodies[wall].state.vel = (0.5, 0.0, 0.0)
    O.engines = [gcd.ContactDynamicsEngine(frictionless=True)]
    O.dt = 0.05
    for k in range(1, 21):
        O.step()
        t = k * O.dt
        assert O.bodies[pusher].state.pos[0] == pytest.approx(-1.2 + 1.0 * t, abs=1e-12)
        assert O.bodies[wall].state.pos[0] == pytest.approx(-3.0 + 0.5 * t, abs=1e-12)
        gap = O.bodies[target].state.pos[0] - O.bodies[pusher].state.pos[0] - 1.0
        assert gap > -1e-6
    # After contact (t = 0.2) the target is pushed at the pusher's speed (theta = 1: perfectly inelastic).
    assert O.bodies[target].state.vel[0] == pytest.approx(1.0, rel=1e-5)
    assert O.bodies[target].state.pos[0] == pytest.approx(-1.2 + 1.0 + 1.0, abs=1e-5)


def test_force_from_O_forces_accelerates_a_disc(O):
    m = material(O)
    a = disc(O, (0.0, 0.0), 0.5, m)
    F = (3.0, -2.0, 0.0)
    O.forces.setPermF(a, F)
    O.forces.setPermT(a, (0, 0, 0.7))
    O.engines = [gcd.ContactDynamicsEngine()]
    O.dt = 0.01
    O.run(25, True)
    s = O.bodies[a].state
    t = 25 * O.dt
    assert s.vel[0] == pytest.approx(F[0] / s.mass * t, rel=1e-9)
    assert s.vel[1] == pytest.approx(F[1] / s.mass * t, rel=1e-9)
    assert s.angVel[2] == pytest.approx(0.7 / s.inertia[2] * t, rel=1e-9)


def test_bad_scene_fails_with_a_clear_message_and_moves_nothing(O):
    m = material(O)
    disc(O, (0.0, 0.5), 0.5, m, vel=(1.0, 0, 0))
    box = O.bodies.append(utils.box((3, 3, 0), (0.5, 0.5, 0.5), material=m))
    O.engines = [gcd.ContactDynamicsEngine(gravity=(0, -9.81, 0))]
    O.dt = 0.01
    before = snapshot(O)
    with pytest.raises(RuntimeError, match="body %d: shape Box is not supported" % box):
        O.step()
    assert snapshot(O) == before
    assert O.iter == 0
    O.bodies.erase(box)
    free = O.bodies.append(utils.sphere((5, 5, 0), 0.5, material=m))  # a 3D sphere
    before = snapshot(O)
    with pytest.raises(RuntimeError, match="body %d: a Sphere free to move out of the xy plane" % free):
        O.step()
    assert snapshot(O) == before
    assert O.iter == 0
    O.bodies.erase(free)
    plain = O.bodies.append(utils.sphere((5, 5, 0), 0.5, material=O.materials.append(yade.wrapper.ElastMat())))
    O.bodies[plain].state.blockedDOFs = "zXY"
    before = snapshot(O)
    with pytest.raises(RuntimeError, match="body %d: material ElastMat has no frictionAngle" % plain):
        O.step()
    assert snapshot(O) == before
    assert O.iter == 0
    O.bodies.erase(plain)
    members = [O.bodies.append(utils.sphere((8 + 0.8 * k, 5, 0), 0.5, material=m)) for k in range(2)]
    clump = O.bodies.clump(members)
    before = snapshot(O)
    with pytest.raises(RuntimeError, match="body %d: clumps are not supported yet" % min([clump] + members)):
        O.step()
    assert snapshot(O) == before
    assert O.iter == 0


def test_a_scene_that_fails_to_read_leaves_the_last_step_reported(O):
    """A body the engine rejects after others were read (an axis-2 wall in 2D; a new disc was added with it)
    leaves info() on the last step that ran, not on a half-read scene."""
    m = material(O)
    disc(O, (0.0, 0.5), 0.5, m)
    O.bodies.append(utils.wall(0.0, axis=1, sense=1, material=m))
    O.engines = [gcd.ContactDynamicsEngine(gravity=(0, -9.81, 0))]
    O.dt = 0.01
    O.step()
    before = dict(gcd.info())
    disc(O, (3.0, 0.5), 0.5, m)  # read before the walls: a half-read scene would count two discs
    bad = O.bodies.append(utils.wall(-1.0, axis=2, sense=1, material=m))
    with pytest.raises(RuntimeError, match="body %d: a Wall with axis 2" % bad):
        O.step()
    after = gcd.info()
    assert (after["walls"], after["discs"], after["iterations"]) == (before["walls"], before["discs"],
                                                                      before["iterations"])
    assert after["wallForces"] == before["wallForces"]


def test_each_contact_takes_the_friction_of_its_own_materials(O):
    """Materials are read once per step each (shared by their bodies): four discs resting on a floor, two
    sharing a material, one with its own and one with a material outside O.materials (id -1), and the
    floor's; every contact's mu is from the smaller of its two friction angles."""
    rough, smooth, floorMat = material(O, friction=0.6), material(O, friction=0.2), material(O, friction=0.4)
    loose = yade.wrapper.FrictMat(young=1e7, poisson=0.3, frictionAngle=0.3, density=1000.0)  # not in O.materials
    ids = [disc(O, (x, 0.5), 0.5, m) for x, m in ((0.0, rough), (3.0, smooth), (6.0, rough), (9.0, loose))]
    floor = O.bodies.append(utils.wall(0.0, axis=1, sense=1, material=floorMat))
    O.engines = [gcd.ContactDynamicsEngine(gravity=(0, -9.81, 0))]
    O.dt = 0.01
    O.step()
    mu = {tuple(c["ids"]): c["mu"] for c in gcd.contacts()}
    assert len(mu) == 4
    for i, angle in zip(ids, (0.4, 0.2, 0.4, 0.3)):  # the smaller friction angle of the pair
        key = (i, floor) if (i, floor) in mu else (floor, i)
        assert mu[key] == pytest.approx(math.tan(angle), rel=1e-12)


def test_bad_settings_are_rejected_when_set():
    with pytest.raises(ValueError, match="theta = 1.5"):
        gcd.ContactDynamicsEngine(theta=1.5)
    with pytest.raises(TypeError, match="unknown attribute"):
        gcd.ContactDynamicsEngine(thetta=1.0)
    e = gcd.ContactDynamicsEngine()
    with pytest.raises(ValueError, match="tolerance"):
        e.tolerance = -1.0
    assert e.tolerance == 1e-6
    assert e.threads == 0  # OpenMP's thread count (YADE's -j), at most 2
    with pytest.raises(ValueError, match=r"threads = -1 is outside its allowed range \[0, 64\]"):
        e.threads = -1
    e.threads = 2
    assert e.threads == 2
    assert e.halvesAfterSplit == 0
    with pytest.raises(ValueError, match=r"halvesAfterSplit = -1 is outside its allowed range \[0, 1000\]"):
        e.halvesAfterSplit = -1
    assert e.releaseJams == 2
    with pytest.raises(ValueError, match=r"releaseJams = 11 is outside its allowed range \[0, 10\]"):
        e.releaseJams = 11
    e.releaseJams = 0
    assert e.releaseJams == 0
    assert e.programReach == 0.1 and e.absoluteReach == 0.5
    with pytest.raises(ValueError, match=r"programReach = -0.5 is outside its allowed range \[0, inf\)"):
        e.programReach = -0.5
    assert e.pairSearch == "auto" and e.reuseOrdering is False
    with pytest.raises(ValueError, match="pairSearch = 'octree' is outside its allowed values"):
        e.pairSearch = "octree"


def test_unconverged_step_raises_and_moves_nothing(O):
    col = collapse.buildColumn(O, particles=150, settleSteps=0, verbose=False)
    O.bodies.erase(col.gate)
    O.engines = [gcd.ContactDynamicsEngine(gravity=(0, -9.81, 0), maxIterations=1, acceptableTolerance=1e-6)]
    O.dt = 0.01
    before = snapshot(O)
    with pytest.raises(RuntimeError, match="did not converge") as failure:
        O.step()
    # The examples read the gcd message out of YADE's wrapper.
    assert study.stepErrorMessage(failure.value).startswith("gcd step at iter 0 did not converge: status "
                                                            "'max iterations'")
    assert snapshot(O) == before
    assert gcd.info()["status"] == "max iterations"
    assert gcd.stepLog()[-1]["status"] == "max iterations"
    assert O.iter == 0
    # The retry runs the engine again (YADE would otherwise skip the PyRunner at the same iteration).
    O.engines[0].maxIterations = 50
    O.step()
    assert O.iter == 1 and gcd.info()["status"] == "solved"
    assert snapshot(O) != before


def test_a_time_step_whose_free_flight_reaches_the_whole_column_is_refused(O):
    # 150 discs, one step as long as the whole collapse: every disc's free flight spans the column, and all
    # 11,175 pairs (74.5 per disc) would be potential contacts. Refused above maxPairsPerGrain, nothing moved.
    col = collapse.buildColumn(O, particles=150, settleSteps=0, verbose=False)
    O.bodies.erase(col.gate)
    engine = gcd.ContactDynamicsEngine(gravity=(0, -9.81, 0))
    assert engine.maxPairsPerGrain == 100
    with pytest.raises(ValueError, match=r"maxPairsPerGrain = 0 is outside its allowed range \[1, inf\)"):
        engine.maxPairsPerGrain = 0
    engine.maxPairsPerGrain = 50
    O.engines = [engine]
    O.dt = 4.0 * math.sqrt(col.height(O) / 9.81)
    before = snapshot(O)
    with pytest.raises(RuntimeError, match=r"time step is too long.*more than 50 potential contacts per disc"):
        O.step()
    assert snapshot(O) == before and O.iter == 0
    engine.maxPairsPerGrain = 100  # all pairs allowed: the step is taken
    O.step()
    assert O.iter == 1 and engine.info()["potentialContacts"] >= 150 * 149 // 2


def test_the_reserve_gives_the_whole_potential_sets_answer_through_the_engine(O):
    # A 150-disc column in long steps (dt-bar 0.3): most potential contacts are far pairs, kept out of the first
    # solve (programReach) and brought in where the answer violates their constraint. The engine with the
    # reserve and the one with the whole set (programReach = absoluteReach) move the discs alike, step after step
    # from the same state; the reserve is listed among the contacts, open, with no force.
    col = collapse.buildColumn(O, particles=150, settleSteps=0, verbose=False)
    O.bodies.erase(col.gate)
    O.dt = 0.3 * math.sqrt(col.height(O) / 9.81)
    ids = [b.id for b in O.bodies if b.dynamic]
    rmean = sum(O.bodies[i].shape.radius for i in ids) / len(ids)
    reserved = gcd.ContactDynamicsEngine(gravity=(0, -9.81, 0), tolerance=1e-9, verifyOverlap=1e-7, label="reserved")
    whole = gcd.ContactDynamicsEngine(gravity=(0, -9.81, 0), tolerance=1e-9, verifyOverlap=1e-7, programReach=0.5,
                                      label="whole")
    assert reserved.programReach == 0.1
    used = added = 0
    for _ in range(5):
        start = [(i, Vector3(O.bodies[i].state.pos), Vector3(O.bodies[i].state.vel), O.bodies[i].state.ori,
                  Vector3(O.bodies[i].state.angVel)) for i in ids]
        O.engines = [reserved]
        O.step()
        mine = {i: Vector3(O.bodies[i].state.pos) for i in ids}
        log = gcd.stepLog("reserved")[-1]
        info = gcd.info("reserved")
        assert log["status"] == "solved" and log["penetration"] < 1e-6
        contacts = gcd.contacts("reserved")
        assert len(contacts) == info["potentialContacts"]
        if log["reserveContacts"] > 0:
            assert all(c["p"] == 0.0 and c["state"] == "open" for c in contacts[-log["reserveContacts"]:])
        used += log["reserveContacts"] > info["potentialContacts"] / 2
        added += log["reserveAdded"]
        for i, pos, vel, ori, w in start:
            b = O.bodies[i]
            b.state.pos, b.state.vel, b.state.ori, b.state.angVel = pos, vel, ori, w
        O.engines = [whole]
        O.step()
        assert gcd.stepLog("whole")[-1]["reserveContacts"] == 0
        assert max((mine[i] - O.bodies[i].state.pos).norm() for i in ids) < 1e-3 * rmean
    assert used >= 3 and added >= 1


def test_column_of_200_discs_runs_without_penetration(O):
    col = collapse.buildColumn(O, particles=200, verbose=False)
    h0 = col.height(O)
    O.bodies.erase(col.gate)
    engine = gcd.ContactDynamicsEngine(gravity=(0, -9.81, 0))
    O.engines = [engine]
    O.dt = 0.04 * math.sqrt(h0 / 9.81)
    mass = sum(O.bodies[i].state.mass for i in col.discs)
    for k in range(20):
        O.step()
        d = engine.info()
        assert d["status"] == "solved"
        assert d["maxOverlap"] < 1e-5, "step %d" % k
        assert d["iterations"] <= 30
    runout, height, keep = collapse.runoutAndHeight(O, col)
    assert 0.1 < runout < 5.0
    assert height < h0 / col.width  # it collapsed
    assert sum(O.bodies[i].state.mass for i in col.discs) == mass


def test_reuse_ordering_analyses_a_changed_pattern_on_the_last_ordering(O):
    """reuseOrdering=True: a step whose contact pattern changed is analysed on the previous ordering (the
    default orders afresh); the run is the same computation with another rounding, so the two columns agree
    to rounding after 12 steps of collapse."""
    runs = []
    for reuse in (False, True):
        O.reset()
        col = collapse.buildColumn(O, particles=200, verbose=False)
        h0 = col.height(O)
        O.bodies.erase(col.gate)
        engine = gcd.ContactDynamicsEngine(gravity=(0, -9.81, 0), reuseOrdering=reuse)
        O.engines = [engine]
        O.dt = 0.04 * math.sqrt(h0 / 9.81)
        kept = changed = 0
        for k in range(12):
            O.step()
            d = engine.info()
            assert d["status"] == "solved", "step %d" % k
            changed += not d["symbolicReused"]
            kept += d["orderingKept"]
        runs.append((kept, changed, [tuple(O.bodies[i].state.pos) for i in col.discs]))
        r = min(O.bodies[i].shape.radius for i in col.discs)
    (fresh_kept, fresh_changed, fresh_pos), (kept, changed, pos) = runs
    assert fresh_kept == 0 and fresh_changed >= 5
    assert kept >= 4 and changed == fresh_changed
    gap = max(max(abs(a[0] - b[0]), abs(a[1] - b[1])) for a, b in zip(fresh_pos, pos))
    print("reuseOrdering: %d of %d analyses kept, positions agree to %.2e min radii" % (kept, changed, gap / r))
    assert gap < 1e-9 * r  # measured 2e-13: rounding only


SAVE_SCRIPT = textwrap.dedent("""
    import json, sys
    sys.path.insert(0, %(here)r)
    import yade
    O = yade.wrapper.Omega()
    import gcd
    from gcd import collapse
    from scenes import snapshot
    mode, path = sys.argv[1], sys.argv[2]
    if mode == "save":
        col = collapse.buildColumn(O, particles=120, verbose=False)
        O.bodies.erase(col.gate)
        O.engines = [gcd.ContactDynamicsEngine(gravity=(0, -9.81, 0), theta=0.8, label="gcdSaved")]
        O.dt = 0.01
        O.run(5, True)
        O.save(path)
        O.run(5, True)
    else:
        O.load(path)
        O.run(5, True)
    print("RESULT " + json.dumps([O.iter, snapshot(O)]))
""")


def _run(mode, path):
    env = dict(os.environ)
    out = subprocess.run([sys.executable, "-c", SAVE_SCRIPT % {"here": HERE}, mode, path], env=env,
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-3000:]
    line = [l for l in out.stdout.splitlines() if l.startswith("RESULT ")][-1]
    return json.loads(line[len("RESULT "):])


def test_saved_scene_continues_identically_in_a_fresh_process(tmp_path):
    path = str(tmp_path / "column.yade.gz")
    uninterrupted = _run("save", path)
    continued = _run("load", path)
    assert continued[0] == uninterrupted[0] == 10
    assert continued[1] == uninterrupted[1]


def test_loadTmp_does_not_reuse_stale_state(O):
    col = collapse.buildColumn(O, particles=120, verbose=False)
    O.bodies.erase(col.gate)
    O.engines = [gcd.ContactDynamicsEngine(gravity=(0, -9.81, 0), theta=0.8)]
    O.dt = 0.01
    O.run(3, True)
    O.saveTmp("gcd")
    O.run(4, True)
    first = snapshot(O)
    O.loadTmp("gcd")
    assert O.iter == 3
    O.run(4, True)
    assert snapshot(O) == first


def test_loadTmp_after_a_failed_step_does_not_reuse_stale_state(O):
    # A failed step keeps its session (the retry follows on); going back with O.loadTmp must still start
    # afresh. The scene is saved with maxIterations = 1, so every step from it fails; run on from it with more,
    # and a failed step with the saved settings again, a session reused after loadTmp would bring the springs
    # of the third step to the first and fail differently from a fresh one.
    m = material(O, friction=0.5)
    for k in range(3):
        disc(O, (0.5 + 1.0 * k, 0.5), 0.5, m)
    disc(O, (1.0, 0.5 + math.sqrt(3) / 2), 0.5, m)
    O.bodies.append(utils.wall(0.0, axis=1, sense=1, material=m))
    beta = math.radians(15)
    engine = gcd.ContactDynamicsEngine(gravity=(9.81 * math.sin(beta), -9.81 * math.cos(beta), 0), dilation=0.0,
                                       maxSplits=0, maxIterations=1)
    O.engines = [engine]
    O.dt = 0.02
    O.saveTmp("start")

    def failedFirstStep():
        with pytest.raises(RuntimeError, match="max iterations"):
            O.step()
        d = gcd.info()  # after loadTmp O.engines[0] is YADE's PyRunner, its label the engine's
        return d["residual"], d["iterations"]

    fresh = failedFirstStep()
    O.loadTmp("start")
    O.engines = [engine]  # the engine object itself, to change its settings
    engine.maxIterations = 50
    for _ in range(3):
        O.step()
    engine.maxIterations = 1
    with pytest.raises(RuntimeError, match="max iterations"):
        O.step()  # its session: maxIterations = 1, the saved settings, and the springs of the third step
    O.loadTmp("start")
    assert O.iter == 0 and failedFirstStep() == fresh


def test_dilation_selects_non_associated_sliding(O):
    # Quasi-static sliding (paper 3.2) through YADE: the first increment lifts by nu du, not mu du.
    m = material(O, friction=math.atan(0.4))
    a = disc(O, (0.0, 1.0), 1.0, m, vel=(0.01, 0, 0))
    O.bodies[a].state.blockedDOFs = "xzXYZ"  # x prescribed, rotation locked
    O.bodies.append(utils.wall(0.0, axis=1, sense=1, material=m))
    O.engines = [gcd.ContactDynamicsEngine(gravity=(0, -9.81, 0), static=True, dilation=0.01, tolerance=1e-10)]
    O.dt = 1.0
    O.step()
    assert O.bodies[a].state.pos[1] - 1.0 == pytest.approx(0.01 * 0.01, abs=1e-7)
    # nu = 0: Coulomb friction without dilation. The weight closes the 1e-4 gap the first increment opened,
    # and the disc slides on without lifting.
    O.engines = [gcd.ContactDynamicsEngine(gravity=(0, -9.81, 0), static=True, dilation=0.0, tolerance=1e-10)]
    for _ in range(2):
        O.step()
        assert O.bodies[a].state.pos[1] == pytest.approx(1.0, abs=1e-9)
        (c,) = gcd.contacts()
        assert abs(c["q"]) == pytest.approx(0.4 * c["p"], rel=1e-6)
    log = gcd.stepLog()
    assert [e["iter"] for e in log] == [1, 2] and all(e["status"] == "solved" for e in log)
    assert all(e["residual"] <= 1e-10 and not e["stalled"] for e in log)
    # The rule checked contact by contact: the loaded contact's gap after the step is nu |slip| = 0.
    assert all(e["flowRuleResidual"] < 1e-8 and e["penetration"] < 1e-8 and e["coneResidual"] < 1e-8 for e in log)
    assert set(gcd.info()) >= {"flowRuleResidual", "penetration", "coneResidual"}
    with pytest.raises(ValueError, match="dilation"):
        gcd.ContactDynamicsEngine(dilation=float("nan"))
    with pytest.raises(ValueError, match=r"tangentialCompliance.*\[0, 10\]"):
        gcd.ContactDynamicsEngine(tangentialCompliance=-0.1)
    with pytest.raises(ValueError, match="identifier"):
        gcd.ContactDynamicsEngine(label="b-1")


def test_export_problem_writes_the_step_program_that_gcd_solve_replays(O, tmp_path):
    """exportProblem: every solve's program in the stored format; gcd-solve on it gives the step's own
    status, iterations and residual (the same iterates)."""
    m = material(O, friction=0.5)
    for k in range(6):
        disc(O, (1.05 * k - 2.6, 0.5 + 0.3 * (k % 2)), 0.5, m)
    O.bodies.append(utils.wall(0.0, axis=1, sense=1, material=m))
    engine = gcd.ContactDynamicsEngine(gravity=(0, -9.81, 0), exportProblem=str(tmp_path / "problems"))
    O.engines = [engine]
    O.dt = 0.02
    O.run(3, True)
    d = engine.info()
    files = sorted(os.listdir(tmp_path / "problems"))
    assert files[:3] == ["step-0.json", "step-1.json", "step-2.json"]
    problem = json.loads((tmp_path / "problems" / "step-2.json").read_text())
    assert problem["n"] == 18 and problem["cones"][0] == {"kind": "orthant", "size": 2}
    out = subprocess.run([os.environ["GCD_SOLVE"], str(tmp_path / "problems" / "step-2.json")],
                         capture_output=True, text=True, check=True)
    replay = json.loads(out.stdout)
    assert replay["status"] == d["status"] and replay["iterations"] == d["iterations"]
    assert replay["residual"] == d["residual"]


def test_settings_defaults_come_from_the_core_and_times_are_named(O):
    """gcd.SETTINGS is read from the C++ settings structs (one place for every default); stepTime is the
    whole step, solveTime the interior-point solves within it."""
    assert gcd.SETTINGS["tolerance"] == 1e-6 and gcd.SETTINGS["maxIterations"] == 50
    assert gcd.SETTINGS["triangulation"] == "regular" and gcd.SETTINGS["static"] is False
    assert set(gcd.SETTINGS) >= {"gravity", "theta", "dilation", "maxSplits", "exportProblem", "mirrorInteractions"}
    m = material(O)
    disc(O, (0.0, 0.5), 0.5, m)
    O.bodies.append(utils.wall(0.0, axis=1, sense=1, material=m))
    engine = gcd.ContactDynamicsEngine(gravity=(0, -9.81, 0))
    O.engines = [engine]
    O.dt = 0.01
    O.step()
    assert 0 < engine.solveTime <= engine.stepTime
    with pytest.raises(ValueError, match="triangulation = 'voronoi' is outside its allowed values"):
        gcd.ContactDynamicsEngine(triangulation="voronoi")


def test_coulomb_column_runs_at_the_defaults_with_the_tangential_spring(O):
    # A 300-disc column released (nu = 0, Coulomb friction). The rigid LCP of such a dense dynamic packing
    # stalls within the first steps; the engine's default tangential spring (tangentialCompliance 0.1, an
    # elastic tangential compliance ~ dt^2) keeps every step: each one accepted, nearly all to the full
    # tolerance, no penetration (normals stay rigid), the spring's elastic slip reported per contact. At the
    # engine defaults: without step splitting (maxSplits = 0) 3-6 of 40 packings of this column (seeds 1-40)
    # have a step that stalls within these 20 steps; with the default maxSplits = 3 all 40 complete.
    column = collapse.buildColumn(O, particles=300, aspect=1.42, verbose=False)
    O.bodies.erase(column.gate)
    h0 = column.height(O)
    O.dt = 4.0 * math.sqrt(h0 / 9.81) / 100
    O.engines = [gcd.ContactDynamicsEngine(gravity=(0, -9.81, 0), dilation=0.0)]
    assert gcd.SETTINGS["tangentialCompliance"] == pytest.approx(0.1) and gcd.SETTINGS["maxSplits"] == 3
    x0 = [O.bodies[i].state.pos[0] for i in column.discs]
    for _ in range(20):
        O.step()
    log = gcd.stepLog()
    assert len(log) == 20 and all(e["status"] in ("solved", "almost solved") for e in log)
    assert sum(e["status"] == "solved" for e in log) >= 16
    assert all(e["penetration"] == 0.0 and e["coneResidual"] < 1e-9 for e in log)
    assert all(e["flowRuleResidual"] < 1e-4 for e in log if e["status"] == "solved")
    cs = gcd.contacts()
    # well inside the cone all of the slip is the spring's (the plastic part is at the solver's tolerance;
    # lightly loaded contacts near the cone may still slide within it, the force-weighted check covers them)
    pMax = max(c["p"] for c in cs)
    sticking = [c for c in cs if c["p"] > 1e-2 * pMax and abs(c["q"]) < 0.95 * c["mu"] * c["p"]]
    assert len(sticking) > 100
    assert max(abs(c["elasticSlip"]) for c in sticking) > 0.05 * column.rMean  # measured: 0.39
    assert max(abs(c["slip"] - c["elasticSlip"]) for c in sticking) < 1e-3 * column.rMean  # measured: 1e-4
    moved = max(O.bodies[i].state.pos[0] - x for i, x in zip(column.discs, x0))
    assert moved > 0.5 * column.rMean  # the column is collapsing, not held


def test_tangential_springs_survive_a_change_of_settings(O):
    # A disc at rest on a floor, pushed sideways by F below the Coulomb limit, nu = 0, rotation locked: the
    # default spring stretches to eps F dt^2 / m and holds. Changing a setting starts a new session of the
    # engine: it takes over the springs' forces, so the disc does not slip again by a whole stretch.
    m = material(O, friction=math.atan(0.4))
    a = disc(O, (0.0, 1.0), 1.0, m)
    O.bodies[a].state.blockedDOFs = "zXYZ"
    O.bodies.append(utils.wall(0.0, axis=1, sense=1, material=m))
    mass, G, dt = O.bodies[a].state.mass, 9.81, 0.01
    F = 0.3 * 0.4 * mass * G
    O.forces.setPermF(a, (F, 0, 0))
    O.engines = [gcd.ContactDynamicsEngine(gravity=(0, -G, 0), dilation=0.0, tolerance=1e-10, label="spring")]
    O.dt = dt
    for _ in range(40):
        O.step()
    stretch = 0.1 * F * dt * dt / mass  # eps_t F dt^2 / m with the default eps_t = 0.1
    x40 = O.bodies[a].state.pos[0]
    assert x40 == pytest.approx(stretch, rel=1e-4)
    O.engines[0].acceptableTolerance = 1e-5  # a new session of the same engine
    for _ in range(40):
        O.step()
    assert O.bodies[a].state.pos[0] == pytest.approx(x40, abs=1e-4 * stretch)
    assert gcd.stepLog("spring")[-1]["status"] == "solved"


def test_the_springs_survive_a_failed_step_and_a_change_of_settings(O):
    """After a step that fails, the usual recovery is to change a setting and step again: the tangential
    springs must keep the forces of the last step that was taken (a change of settings starts a new solver
    session), so that the retried step is the one an engine with those settings from the start would take."""
    def build():
        O.reset()
        m = material(O, friction=0.5)
        for k in range(3):
            disc(O, (0.5 + 1.0 * k, 0.5), 0.5, m)
        disc(O, (1.0, 0.5 + math.sqrt(3) / 2), 0.5, m)
        O.bodies.append(utils.wall(0.0, axis=1, sense=1, material=m))
        beta = math.radians(15)  # below the friction angle: the contacts stick, their springs loaded
        engine = gcd.ContactDynamicsEngine(gravity=(9.81 * math.sin(beta), -9.81 * math.cos(beta), 0),
                                           dilation=0.0, maxSplits=0)
        O.engines = [engine]
        O.dt = 0.02
        return engine

    build()
    for _ in range(4):
        O.step()
    uninterrupted = snapshot(O)
    engine = build()
    for _ in range(3):
        O.step()
    before = snapshot(O)
    engine.maxIterations = 1  # the step needs 4: it fails and moves nothing
    with pytest.raises(RuntimeError, match="max iterations"):
        O.step()
    assert snapshot(O) == before and O.iter == 3
    engine.maxIterations = 50
    O.step()
    assert O.iter == 4 and snapshot(O) == uninterrupted


def test_a_jammed_coulomb_step_is_released_by_a_softer_spring_at_its_jammed_contact(O):
    # The Coulomb column with every step taken whole (no splitting), from one packing, run twice: with
    # releaseJams and without. The two runs are the same step for step until the first step whose solve
    # jams (which step that is depends on the solver's rounding and its residuals); there the released run
    # softens the spring of one to a few contacts, keeps the round only if it lowers the residual, and
    # reports the softened contacts; the rule then holds contact by contact with the softened spring's
    # elastic slip (the springs' remembered forces carried through). The plain run fails that step. Packing
    # 3: since the supervariables' graph is analysed itself (tenth session; the same fill within 1 %, other
    # rounding) the first jam of packing 1, at its 10th step, is one that two rounds do not release (the
    # step then goes to halves in a default run); packing 3 jams at its 3rd step, released in 35 iterations.
    g = 9.81
    col = collapse.buildColumn(O, particles=1500, aspect=1.42, mu=0.5, seed=3, verbose=False)
    tscale = math.sqrt(col.height(O) / g)
    O.bodies.erase(col.gate)
    O.saveTmp("released")
    runs = {}
    for release in (2, 0):
        O.loadTmp("released")  # the same packing, a fresh engine session, relaxed springs
        engine = gcd.ContactDynamicsEngine(gravity=(0, -g, 0), theta=1.0, dilation=0.0, releaseJams=release,
                                           maxSplits=0, splitAlmostSolved=0)
        O.engines = [engine]
        O.dt = 4.0 * tscale / 100
        records = []
        for _ in range(14 if release else len(runs[2])):  # the plain run up to the released run's jam
            try:
                O.step()
            except RuntimeError:  # gcd.StepError through YADE's PyRunner: nothing moved, info() has the solve
                assert not release, "the released run failed a step"
                runs[release] = records + [dict(engine.info())]
                break
            d = dict(engine.info())
            assert gcd.stepLog()[-1]["softenedContacts"] == d["softenedContacts"]
            records.append(d)
            if d["softenedContacts"] > 0:
                break
        runs.setdefault(release, records)
    released, plain = runs[2], runs[0]
    k = len(released) - 1
    assert released[k]["softenedContacts"] >= 1, "no step of the first 14 jammed: the test needs another column"
    # at most 1 % of the contacts (at least 10) per round, two rounds
    assert released[k]["softenedContacts"] <= 2 * max(10, 0.01 * released[k]["potentialContacts"])
    assert all(r["softenedContacts"] == 0 for r in plain)
    for a, b in zip(released[:k], plain[:k]):  # the same steps until the jam
        assert a["residual"] == b["residual"] and a["iterations"] == b["iterations"]
    assert released[k]["residual"] < plain[k]["residual"]
    assert released[k]["status"] in ("solved", "almost solved")
    assert len(plain) == k + 1 and plain[k]["status"] == "stalled"  # the plain run fails the jammed step
    d = released[k]
    assert d["flowRuleResidual"] < 1e-4 and d["coneResidual"] < 1e-6 and d["penetration"] < 1e-5
