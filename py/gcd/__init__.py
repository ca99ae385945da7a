"""gcd: implicit granular contact dynamics (Krabbenhoft et al. 2012) for YADE.

    import gcd
    O.engines = [gcd.ContactDynamicsEngine(gravity=(0, -9.81, 0), theta=1.0)]
    O.dt = 0.01
    O.run(100, True)

The engine replaces ForceResetter/collider/InteractionLoop/NewtonIntegrator: each step it reads the scene
(Sphere bodies: discs in the xy plane with blockedDOFs 'zXY', or 3D spheres; Walls, FrictMat friction angles,
O.forces), solves one convex program and writes pos, ori, vel and angVel back. See README.md.
"""
import yade  # noqa: F401  (registers YADE's Vector3/Quaternion converters before _gcd loads)

from ._gcd import deposit, depositSpheres
from .engine import (ContactDynamicsEngine, StepError, ShortStepWarning, info, contacts, stepLog, wallForces,
                     setPlatenForce, mirrorLoop, SETTINGS)

__all__ = ["ContactDynamicsEngine", "StepError", "ShortStepWarning", "info", "contacts", "stepLog", "wallForces",
           "setPlatenForce", "mirrorLoop", "deposit", "depositSpheres", "SETTINGS"]
