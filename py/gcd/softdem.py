"""Side by side with YADE's soft-contact DEM: one scene, either engine, switched with one argument.

    from gcd import softdem
    softdem.useEngine(O, "soft", gravity=(0, -9.81, 0), young=1e7)   # YADE's standard DEM, dt from PWaveTimeStep
    softdem.useEngine(O, "gcd", gravity=(0, -9.81, 0), dt=0.004)     # gcd, the given step

The soft engines are YADE's standard set: ForceResetter, InsertionSortCollider (sphere and wall bounds),
InteractionLoop (Ig2_Sphere_Sphere_ScGeom, Ig2_Wall_Sphere_ScGeom, Ip2_FrictMat_FrictMat_FrictPhys,
Law2_ScGeom_FrictPhys_CundallStrack) and NewtonIntegrator with the same gravity, no damping.
"""
import yade
from yade import utils, wrapper

from .engine import ContactDynamicsEngine


def softEngines(gravity, damping=0.0):
    return [
        wrapper.ForceResetter(),
        wrapper.InsertionSortCollider([wrapper.Bo1_Sphere_Aabb(), wrapper.Bo1_Wall_Aabb()]),
        wrapper.InteractionLoop([wrapper.Ig2_Sphere_Sphere_ScGeom(), wrapper.Ig2_Wall_Sphere_ScGeom()],
                                [wrapper.Ip2_FrictMat_FrictMat_FrictPhys()],
                                [wrapper.Law2_ScGeom_FrictPhys_CundallStrack()]),
        wrapper.NewtonIntegrator(gravity=gravity, damping=damping, label="newton"),
    ]


def useEngine(O, engine, gravity=(0.0, 0.0, 0.0), dt=None, young=None, dtSafety=0.5, damping=0.0, **gcdSettings):
    """Sets O.engines (and O.dt) for `engine` ('gcd' or 'soft'); returns O.dt.

    gcd: a ContactDynamicsEngine with `gravity` and `gcdSettings`; `dt` is required.
    soft: YADE's standard engines; `young` (if given) is set on every FrictMat first, and O.dt is
    dtSafety * utils.PWaveTimeStep() unless `dt` is given."""
    gravity = tuple(float(g) for g in gravity) + (0.0,) * (3 - len(gravity))
    if engine == "gcd":
        if dt is None:
            raise ValueError("useEngine('gcd'): give dt (gcd takes the time step you choose)")
        O.engines = [ContactDynamicsEngine(gravity=gravity, **gcdSettings)]
        O.dt = dt
    elif engine == "soft":
        if gcdSettings:
            raise TypeError("useEngine('soft'): gcd settings %s do not apply" % sorted(gcdSettings))
        if young is not None:
            for m in O.materials:
                m.young = float(young)
        O.interactions.clear()
        O.engines = softEngines(gravity, damping)
        O.dt = dt if dt is not None else dtSafety * utils.PWaveTimeStep()
    else:
        raise ValueError("engine = %r is outside its allowed values ('gcd', 'soft')" % (engine,))
    return O.dt
