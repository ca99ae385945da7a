"""Granular column collapse (paper 5.1, Figs. 6-8): building the column in YADE and measuring the deposit.

Shared by examples/column_collapse.py and the tests. Lengths in metres, the column against a smooth wall at
x = 0 (the symmetry plane), on a base y = 0 with the grains' friction, held on the right by a gate wall that
is removed to release it.
"""
import math

import numpy

import yade
from yade import utils

from ._gcd import deposit
from .engine import ContactDynamicsEngine


def discMassInertia(radius, density, thickness):
    """2D disc values (mass of a disc of the given thickness, inertia m r^2 / 2), as YADE's own 2D examples
    set them: YADE gives a sphere 3D values otherwise."""
    m = density * math.pi * radius ** 2 * thickness
    return m, 0.5 * m * radius ** 2


def radiusRange(rMean, sizeRatio):
    """(rMin, rMax, mean r^2) of diameters uniform in [d_min, d_max] with d_max/d_min = sizeRatio."""
    rMin = 2.0 * rMean / (1.0 + sizeRatio)
    rMax = sizeRatio * rMin
    return rMin, rMax, (rMax ** 3 - rMin ** 3) / (3.0 * (rMax - rMin))


def appendDiscs(O, particles, rMean, sizeRatio, width, density, material, seed):
    """Deposits `particles` discs in [0, width] above y = 0 (gcd.deposit) as YADE spheres moving in the xy
    plane with 2D disc mass and inertia (thickness 2 rMean). Returns their ids."""
    rMin, rMax, _ = radiusRange(rMean, sizeRatio)
    ids = []
    for x, y, r in deposit(particles, rMin, rMax, width, seed):
        b = utils.sphere((x, y, 0.0), r, material=material)
        b.state.blockedDOFs = "zXY"
        b.state.mass, inertia = discMassInertia(r, density, 2.0 * rMean)
        b.state.inertia = (inertia, inertia, inertia)
        ids.append(O.bodies.append(b))
    return ids


class Column:
    """Ids and geometry of a column built by buildColumn."""

    def __init__(self, discs, base, wall, gate, width, rMean):
        self.discs = discs      # body ids of the grains
        self.base = base        # id of the base wall (y = 0)
        self.wall = wall        # id of the smooth left wall (x = 0)
        self.gate = gate        # id of the gate (x = width), or None once removed
        self.width = width      # L0
        self.rMean = rMean

    def height(self, O):
        return max(O.bodies[i].state.pos[1] + O.bodies[i].shape.radius for i in self.discs)


def buildColumn(O, particles=1500, aspect=1.42, mu=0.5, rMean=1e-3, sizeRatio=2.3, density=2600.0,
                porosity=0.18, seed=1, settleSteps=30, gravity=9.81, verbose=True):
    """Builds a dense column of `particles` discs (diameters uniform with d_max/d_min = sizeRatio) of
    aspect h0/L0 close to `aspect` in a fresh scene of Omega O, settled with gcd itself (frictionless, so
    that it packs densely, then at rest). Returns a Column."""
    O.reset()
    _, _, meanR2 = radiusRange(rMean, sizeRatio)
    area = particles * math.pi * meanR2 / (1.0 - porosity)
    width = math.sqrt(area / aspect)
    grains = O.materials.append(yade.wrapper.FrictMat(young=1e7, poisson=0.3, frictionAngle=math.atan(mu),
                                                      density=density, label="grains"))
    smooth = O.materials.append(yade.wrapper.FrictMat(young=1e7, poisson=0.3, frictionAngle=0.0,
                                                      density=density, label="smooth"))
    ids = appendDiscs(O, particles, rMean, sizeRatio, width, density, grains, seed)
    base = O.bodies.append(utils.wall(0.0, axis=1, sense=1, material=grains))
    wall = O.bodies.append(utils.wall(0.0, axis=0, sense=1, material=smooth))
    gate = O.bodies.append(utils.wall(width, axis=0, sense=-1, material=smooth))
    column = Column(ids, base, wall, gate, width, rMean)
    if settleSteps > 0:
        h = column.height(O)
        O.engines = [ContactDynamicsEngine(gravity=(0, -gravity, 0), frictionless=True, label="gcdSettle")]
        O.dt = 0.04 * math.sqrt(h / gravity)
        for k in range(settleSteps):
            O.step()
        for i in ids:
            O.bodies[i].state.vel = (0, 0, 0)
            O.bodies[i].state.angVel = (0, 0, 0)
        O.engines = []
        O.resetTime()
    if verbose:
        h = column.height(O)
        print("column: %d discs, L0 = %.4g m, h0 = %.4g m, a = h0/L0 = %.3f, porosity %.3f"
              % (len(ids), width, h, h / width, columnPorosity(O, column)), flush=True)
    return column


def discArrays(O, ids):
    """(N, 3) array of x, y, radius."""
    return numpy.array([(O.bodies[i].state.pos[0], O.bodies[i].state.pos[1], O.bodies[i].shape.radius)
                        for i in ids])


def columnPorosity(O, column):
    """Porosity of [0, L0] x [0, 0.9 h0]: disc area inside (circular segments cut by the top line)."""
    d = discArrays(O, column.discs)
    top = 0.9 * column.height(O)
    x, y, r = d[:, 0], d[:, 1], d[:, 2]
    h = numpy.clip(top - (y - r), 0.0, 2 * r)
    solid = r ** 2 * numpy.arccos((r - h) / r) - (r - h) * numpy.sqrt(numpy.maximum(0.0, 2 * r * h - h * h))
    return 1.0 - solid.sum() / (column.width * top)


def connectedDeposit(d, rMean, tolerance=0.1):
    """Indices of the discs connected (gap below tolerance * rMean) to the discs touching the wall x = 0:
    the deposit, without grains that rolled off on their own. The candidate pairs come from a k-d tree
    (centres closer than twice the largest radius plus the tolerance), so memory grows with the discs, not
    their square."""
    from scipy.spatial import cKDTree

    n = len(d)
    reach = 2.0 * d[:, 2].max() + tolerance * rMean
    pairs = cKDTree(d[:, :2]).query_pairs(reach, output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    dx, dy = d[i, 0] - d[j, 0], d[i, 1] - d[j, 1]
    gap = numpy.sqrt(dx * dx + dy * dy) - d[i, 2] - d[j, 2]
    near = gap < tolerance * rMean
    i, j = i[near], j[near]
    heads = numpy.concatenate([i, j])  # each pair both ways: adjacency lists by head
    order = numpy.argsort(heads, kind="stable")
    ends = numpy.concatenate([j, i])[order]
    start = numpy.searchsorted(heads[order], numpy.arange(n + 1))
    seen = numpy.zeros(n, bool)
    frontier = list(numpy.nonzero(d[:, 0] - d[:, 2] < tolerance * rMean)[0])
    seen[frontier] = True
    while frontier:
        k = frontier.pop()
        for m in ends[start[k]:start[k + 1]]:
            if not seen[m]:
                seen[m] = True
                frontier.append(m)
    return numpy.nonzero(seen)[0]


def surfaceProfile(d, binWidth):
    """Surface height of the discs on bins of binWidth from x = 0: list of (x centre, height)."""
    xmax = (d[:, 0] + d[:, 2]).max()
    nbins = int(math.ceil(xmax / binWidth))
    top = numpy.zeros(nbins)
    for x, y, r in d:
        lo, hi = int(max(0, (x - r) // binWidth)), int(min(nbins - 1, (x + r) // binWidth))
        for b in range(lo, hi + 1):
            xc = (b + 0.5) * binWidth
            if abs(xc - x) <= r:
                top[b] = max(top[b], y + math.sqrt(r * r - (xc - x) ** 2))
    return [((b + 0.5) * binWidth, top[b]) for b in range(nbins)]


def runoutP99(O, column):
    """(L_99 - L0)/L0 with L_99 the 99th percentile of the grains' fronts x + r: a run-out that ignores
    the farthest 1 % of grains but, unlike the connected front, counts grains that separated from the pile."""
    d = discArrays(O, column.discs)
    return (float(numpy.percentile(d[:, 0] + d[:, 2], 99.0)) - column.width) / column.width


def runoutAndHeight(O, column):
    """(runout (L_inf - L0)/L0, final height H_inf/L0, deposit indices): L_inf is the front of the
    connected deposit, H_inf its highest point."""
    d = discArrays(O, column.discs)
    keep = connectedDeposit(d, column.rMean)
    dep = d[keep]
    front = (dep[:, 0] + dep[:, 2]).max()
    height = (dep[:, 1] + dep[:, 2]).max()
    return (front - column.width) / column.width, height / column.width, keep
