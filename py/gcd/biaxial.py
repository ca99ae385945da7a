"""Biaxial test (paper 5.2, Figs. 10-12): a square specimen of discs between a fixed base, a fixed left
wall, a force-controlled right platen (sigma3 times the current height) and a strain-controlled top platen.

Shared by examples/biaxial.py and the tests. The specimen is prepared by isotropic compression to sigma3
with gcd itself (dynamic steps, frictionless grains, both platens force-controlled), then sheared in the
static limit (eq. 35): each step is a pseudo-time increment of the top platen.
"""
import math

import numpy

import yade
from yade import utils

from ._gcd import deposit
from .collapse import discMassInertia
from .engine import ContactDynamicsEngine, info, setPlatenForce, wallForces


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


def buildSpecimen(O, particles=1000, sigma3=125.0, rMean=1.0, sizeRatio=2.3, density=1.0, seed=1,
                  compressionSteps=120, verbose=True):
    """Deposits `particles` discs in a square box and compresses them isotropically to sigma3 (frictionless,
    dynamic gcd steps). Returns a Specimen at rest, friction still zero."""
    O.reset()
    rMin = 2.0 * rMean / (1.0 + sizeRatio)
    rMax = sizeRatio * rMin
    meanR2 = (rMax ** 3 - rMin ** 3) / (3.0 * (rMax - rMin))
    width = math.sqrt(particles * math.pi * meanR2 / 0.8)
    mat = O.materials.append(yade.wrapper.FrictMat(young=1e7, poisson=0.3, frictionAngle=0.0, density=density,
                                                   label="grains"))
    smooth = O.materials.append(yade.wrapper.FrictMat(young=1e7, poisson=0.3, frictionAngle=0.0,
                                                      density=density, label="platens"))
    thickness = 2.0 * rMean
    ids = []
    top = 0.0
    for x, y, r in deposit(particles, rMin, rMax, width, seed):
        b = utils.sphere((x, y, 0.0), r, material=mat)
        b.state.blockedDOFs = "zXY"
        b.state.mass, j = discMassInertia(r, density, thickness)
        b.state.inertia = (j, j, j)
        ids.append(O.bodies.append(b))
        top = max(top, y + r)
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
