"""Biaxial test (paper 5.2, Figs. 10-12): a square specimen of discs between a fixed base, a fixed left
wall, a force-controlled right platen (sigma3 times the current height) and a strain-controlled top platen.

Shared by examples/biaxial.py and the tests. The specimen is prepared by isotropic compression to sigma3
with gcd itself (dynamic steps, frictionless grains, both platens force-controlled), then sheared in the
static limit (eq. 35): each step is a pseudo-time increment of the top platen.
"""
import math
import time

import yade
from yade import utils

from .collapse import appendDiscs, radiusRange
from .engine import ContactDynamicsEngine, setPlatenForce, wallForces
from . import softdem


class Specimen:
    def __init__(self, discs, base, left, right, top, rMean, material):
        self.discs, self.base, self.left, self.right, self.top = discs, base, left, right, top
        self.rMean = rMean
        self.material = material

    def width(self, O):
        return O.bodies[self.right].state.pos[0] - O.bodies[self.left].state.pos[0]

    def height(self, O):
        return O.bodies[self.top].state.pos[1] - O.bodies[self.base].state.pos[1]

    def porosity(self, O):
        area = sum(math.pi * O.bodies[i].shape.radius ** 2 for i in self.discs)
        return 1.0 - area / (self.width(O) * self.height(O))

    def stresses(self, O, label):
        """(sigma1, sigma3): contact force on the top platen over the width, on the right one over the
        height (per unit thickness)."""
        f = wallForces(label)
        return f[self.top][1] / self.width(O), f[self.right][0] / self.height(O)


def addArguments(parser):
    """The biaxial examples' common options: --out, --particles, --mu, --steps, --strain, --sigma3, --seed,
    --compression-steps (the paper's 5.2 set-up by default)."""
    p = parser
    p.add_argument("--out", required=True)
    p.add_argument("--particles", type=int, default=1000)
    p.add_argument("--mu", type=float, default=math.tan(math.radians(30.0)))
    p.add_argument("--steps", type=int, default=150)
    p.add_argument("--strain", type=float, default=0.15)
    p.add_argument("--sigma3", type=float, default=125.0)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--compression-steps", type=int, default=120, help="dynamic steps of isotropic compression")


def specimenFromArguments(O, args):
    """The specimen of addArguments' options, built and compressed (buildSpecimen), with the grains' friction
    set to args.mu for the shear. Returns (Specimen, preparation wall time in seconds)."""
    t0 = time.time()
    spec = buildSpecimen(O, particles=args.particles, sigma3=args.sigma3, seed=args.seed,
                         compressionSteps=args.compression_steps)
    O.materials[spec.material].frictionAngle = math.atan(args.mu)
    return spec, time.time() - t0


def buildSpecimen(O, particles=1000, sigma3=125.0, rMean=1.0, sizeRatio=2.3, density=1.0, seed=1,
                  compressionSteps=120, verbose=True):
    """Deposits `particles` discs in a square box and compresses them isotropically to sigma3 (frictionless,
    dynamic gcd steps). Returns a Specimen at rest, friction still zero."""
    O.reset()
    _, _, meanR2 = radiusRange(rMean, sizeRatio)
    width = math.sqrt(particles * math.pi * meanR2 / 0.8)
    mat = O.materials.append(yade.wrapper.FrictMat(young=1e7, poisson=0.3, frictionAngle=0.0, density=density,
                                                   label="grains"))
    smooth = O.materials.append(yade.wrapper.FrictMat(young=1e7, poisson=0.3, frictionAngle=0.0,
                                                      density=density, label="platens"))
    ids = appendDiscs(O, particles, rMean, sizeRatio, width, density, mat, seed)
    top = max(O.bodies[i].state.pos[1] + O.bodies[i].shape.radius for i in ids)
    base = O.bodies.append(utils.wall(0.0, axis=1, sense=1, material=smooth))
    left = O.bodies.append(utils.wall(0.0, axis=0, sense=1, material=smooth))
    right = O.bodies.append(utils.wall(width, axis=0, sense=-1, material=smooth))
    topId = O.bodies.append(utils.wall(top, axis=1, sense=-1, material=smooth))
    spec = Specimen(ids, base, left, right, topId, rMean, mat)
    mass = sum(O.bodies[i].state.mass for i in ids)
    for w in (right, topId):
        O.bodies[w].state.mass = 0.05 * mass
    engine = ContactDynamicsEngine(label="gcdCompression")
    O.engines = [engine]
    # Gentle compression: the free platen would travel a tenth of a radius in the first step, and every ten
    # steps all motion is stopped (a quasi-static relaxation), so no grain is ever driven through a wall.
    O.dt = math.sqrt(0.2 * rMean * 0.05 * mass / (sigma3 * width))
    for k in range(compressionSteps):
        setPlatenForce(O, right, -sigma3 * spec.height(O))
        setPlatenForce(O, topId, -sigma3 * spec.width(O))
        O.step()
        if k % 10 == 9:
            for i in ids + [right, topId]:
                O.bodies[i].state.vel = (0, 0, 0)
                O.bodies[i].state.angVel = (0, 0, 0)
    for i in ids:
        O.bodies[i].state.vel = (0, 0, 0)
        O.bodies[i].state.angVel = (0, 0, 0)
    for w in (right, topId):
        O.bodies[w].state.vel = (0, 0, 0)
    O.engines = []
    O.resetTime()
    if verbose:
        s1, s3 = spec.stresses(O, "gcdCompression")
        print("specimen: %d discs, %.4g x %.4g, porosity %.3f, sigma1 %.4g sigma3 %.4g after isotropic "
              "compression" % (len(ids), spec.width(O), spec.height(O), spec.porosity(O), s1, s3), flush=True)
    return spec


def _row(O, spec, W0, H0, s1, s3):
    """(axial strain, sigma1, sigma3, sin phi (eq. 58, measured stresses), phi [deg], volumetric strain,
    dilation positive)."""
    ea = (H0 - spec.height(O)) / H0
    ev = (spec.width(O) * spec.height(O) - W0 * H0) / (W0 * H0)
    sinphi = (s1 - s3) / (s1 + s3)
    return (ea, s1, s3, sinphi, math.degrees(math.asin(max(-1.0, min(1.0, sinphi)))), ev)


def shearStatic(O, spec, steps=150, strain=0.15, sigma3=125.0, label="gcdBiaxial", log=print):
    """Shears the specimen with gcd in the static limit: the top platen down by strain*H0/steps per
    increment, the right platen at sigma3 times the current height. Returns a dict with rows (see _row),
    iterations, stepSeconds, failed, wallTime."""
    engine = ContactDynamicsEngine(static=True, label=label)
    O.engines = [engine]
    O.dt = 1.0  # pseudo-time
    W0, H0 = spec.width(O), spec.height(O)
    O.bodies[spec.top].state.blockedDOFs = "xyzXYZ"
    O.bodies[spec.top].state.vel = (0, -strain * H0 / steps, 0)
    O.forces.setPermF(spec.top, (0, 0, 0))
    out = {"rows": [], "iterations": [], "stepSeconds": [], "failed": 0}
    t0 = time.time()
    for k in range(1, steps + 1):
        setPlatenForce(O, spec.right, -sigma3 * spec.height(O))
        try:
            O.step()
        except RuntimeError as e:
            out["failed"] += 1
            log("step %d failed: %s" % (k, str(e).splitlines()[0][:160]))
            break
        d = engine.info()
        out["iterations"].append(d["iterations"])
        out["stepSeconds"].append(d["stepSeconds"])
        s1, s3 = spec.stresses(O, label)
        row = _row(O, spec, W0, H0, s1, s3)
        out["rows"].append(row)
        log("step %3d/%d  eps_a %.4f  sigma1 %8.2f  sigma3 %7.2f  sin(phi) %.3f  eps_v %+.4f  %s in %2d "
            "iterations, %.3f s" % (k, steps, row[0], s1, s3, row[3], row[5], d["status"], d["iterations"],
                                     d["stepSeconds"]))
    out["wallTime"] = time.time() - t0
    return out


def shearSoft(O, spec, strain=0.15, sigma3=125.0, young=None, inertialNumber=1e-3, consolidation=5000,
              maxSteps=400000, samples=150, log=print):
    """Shears the same specimen with YADE's soft-contact DEM (gcd.softdem): the top wall at a constant speed
    chosen for a quasi-static inertial number, the right wall servo-controlled to sigma3 (its velocity
    proportional to the stress error), after `consolidation` steps with both walls servo-controlled.
    Young's modulus: 1e4 sigma3 by default (overlaps ~1e-4 of a radius). Runs at most maxSteps shear steps
    (then `extrapolated` with the wall time scaled by steps). Returns a dict like shearStatic's, plus steps,
    dt, young, extrapolated."""
    young = 1e4 * sigma3 if young is None else young
    for i in (spec.right, spec.top):
        O.bodies[i].state.blockedDOFs = "xyzXYZ"
        O.bodies[i].state.vel = (0, 0, 0)
        O.forces.setPermF(i, (0, 0, 0))
    dt = softdem.useEngine(O, "soft", young=young)
    W0, H0 = spec.width(O), spec.height(O)
    dMean = 2.0 * spec.rMean
    density = O.materials[spec.material].density
    rate = inertialNumber / (dMean * math.sqrt(density / sigma3))  # I = rate d sqrt(rho / p)
    vTop = rate * H0
    shearSteps = int(math.ceil(strain / (rate * dt)))
    todo = min(shearSteps, maxSteps)
    every = max(1, todo // samples)

    smoothed = {}

    def servo(wall, axis, target, vref):
        # Wall speed proportional to the relative error of the smoothed stress (gain 5, at most 10 vref):
        # too much stress moves the right wall out (+x) or the top wall up (+y).
        f = abs(O.forces.f(wall)[axis])
        length = spec.height(O) if axis == 0 else spec.width(O)
        smoothed[wall] = 0.98 * smoothed.get(wall, f / length) + 0.02 * f / length
        err = (smoothed[wall] - target) / target
        v = [0.0, 0.0, 0.0]
        v[axis] = vref * max(-10.0, min(10.0, 5.0 * err))
        O.bodies[wall].state.vel = tuple(v)

    for k in range(consolidation):
        O.step()
        servo(spec.right, 0, sigma3, vTop)
        servo(spec.top, 1, sigma3, vTop)
    O.bodies[spec.top].state.vel = (0, -vTop, 0)
    W0, H0 = spec.width(O), spec.height(O)
    out = {"rows": [], "iterations": [], "stepSeconds": [], "failed": 0, "steps": shearSteps, "dt": dt,
           "young": young, "extrapolated": todo < shearSteps}
    t0 = time.time()
    for k in range(1, todo + 1):
        O.step()
        servo(spec.right, 0, sigma3, vTop)
        top = abs(O.forces.f(spec.top)[1]) / spec.width(O)
        smoothed[spec.top] = 0.98 * smoothed.get(spec.top, top) + 0.02 * top
        if k % every == 0:
            s1, s3 = smoothed[spec.top], smoothed[spec.right]
            out["rows"].append(_row(O, spec, W0, H0, s1, s3))
            if k % (every * 10) == 0:
                r = out["rows"][-1]
                log("soft step %d/%d  eps_a %.4f  sigma1 %.2f  sigma3 %.2f  sin(phi) %.3f  eps_v %+.4f"
                    % (k, shearSteps, r[0], r[1], r[2], r[3], r[5]))
    wall = time.time() - t0
    out["wallTime"] = wall * shearSteps / todo
    return out
