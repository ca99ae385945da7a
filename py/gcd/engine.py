"""The gcd engine for O.engines: a PyRunner whose command carries the engine's settings.

Keeping the settings in the PyRunner's command string (as JSON) is what makes O.save/O.load work: YADE saves
the command with the scene, and in a fresh process the loaded PyRunner imports gcd and goes on with the same
settings. Solver workspaces live in this module, keyed by the engine's label, and are dropped whenever
O.iter does not follow on from the last step (O.loadTmp, O.load, O.reset): no stale state is reused. The
tangential springs of non-associated sliding (tangentialCompliance) remember the force of each contact from
the previous step: they are kept when only the settings change (also when the change follows a step that
failed: the retry is that step with the springs of the step before), and start relaxed after a jump of
O.iter (a reloaded scene's contacts carry no stored force; their first step stretches the springs again).
"""
import json
import warnings

import yade
from yade import wrapper

from . import _gcd

#: Engine attributes and their defaults (YADE-style camelCase), read from the core's settings structs (the C++
#: StepSettings, SolverSettings and ContactSettings hold every default, with its meaning and range); README.md
#: has the table. Only mirrorInteractions (mirror active contacts as YADE interactions, for utils.getStress
#: and co.) is the Python side's own.
SETTINGS = dict(_gcd.defaults())
SETTINGS["mirrorInteractions"] = False

_LABEL = "gcdEngine"

#: A step whose tolerance resolves the contact forces more coarsely than this fraction of the grains' weights
#: (info()["forceResolution"]) is warned about, once per engine session.
FORCE_RESOLUTION_WARNING = 1e-2


class ShortStepWarning(UserWarning):
    """The tolerance, in the program's length unit, does not resolve the contact forces at the level of the
    grains' weights: a step short against sqrt(r / g) with loadLengthFactor 0 or large, or a loose tolerance
    (docs/formulation.md, "Scaling" and "Residuals")."""


class StepError(RuntimeError):
    """A step that did not converge. `info` holds the solver's diagnostics; no body was moved."""

    def __init__(self, message, info):
        super().__init__(message)
        self.info = info


class _Session:
    """Solver workspace of one engine label."""

    def __init__(self, key):
        self.key = key
        settings = json.loads(key)
        self.stepper = _gcd.YadeStepper(settings)
        self.mirror = settings.get("mirrorInteractions", False)
        self.lastIter = None  # O.iter of the last step taken (a failed one is not), here or in the session before
        self.log = []
        self.warned = False


_sessions = {}


def _session(label, key, iteration):
    s = _sessions.get(label)
    follows = s is not None and (s.lastIter is None or iteration == s.lastIter + 1)
    if s is None or s.key != key or not follows:
        old = s
        s = _Session(key)
        if old is not None and follows and old.lastIter is not None:
            # New settings on the same run (also right after a step that failed, whose retry this is): the
            # tangential springs keep the forces of the last step taken.
            s.stepper.setTangentialForces(old.stepper.tangentialForces())
            s.lastIter = old.lastIter
        _sessions[label] = s
    return s


def _rearm(O, label):
    """After a failed step YADE does not count the iteration, but the PyRunner has marked it as run and
    would skip the retry: make it run again at the same O.iter."""
    for e in O.engines:
        if isinstance(e, wrapper.PyRunner) and e.label == label:
            e.iterLast = O.iter - 1


def _run(label, key):
    """The PyRunner command: one step of the scene."""
    O = yade.wrapper.Omega()
    s = _session(label, key, O.iter)
    try:
        if s.mirror and not any(isinstance(e, wrapper.InteractionLoop) for e in O.engines):
            raise ValueError("mirrorInteractions needs YADE's interaction dispatchers: add gcd.mirrorLoop() to "
                             "O.engines, after the gcd engine")
        solved = s.stepper.step(O)
    except Exception:
        _rearm(O, label)
        raise
    d = s.stepper.info()
    s.log.append({"iter": O.iter, "time": O.time, "status": d["status"], "stalled": d["stalled"],
                  "iterations": d["iterations"], "residual": d["residual"], "looseGrains": d.get("looseGrains"),
                  "looseDiscs": d.get("looseGrains"),
                  "substeps": d.get("substeps", 1), "softenedContacts": d.get("softenedContacts", 0),
                  "reserveContacts": d.get("reserveContacts", 0), "reserveAdded": d.get("reserveAdded", 0),
                  "flowRuleResidual": d.get("flowRuleResidual"),
                  "penetration": d.get("penetration"), "coneResidual": d.get("coneResidual"),
                  "forceResolution": d.get("forceResolution"), "seconds": d.get("stepSeconds")})
    resolution = d.get("forceResolution") or 0.0
    if resolution > FORCE_RESOLUTION_WARNING and not s.warned:
        s.warned = True
        opts = json.loads(key)
        warnings.warn(
            "gcd engine %r at iter %d: with O.dt = %g s, tolerance = %g and loadLengthFactor = %g the contact "
            "forces are resolved no better than %.2g of the grains' weights (a gap error of one tolerance of the "
            "program's length unit moves a force by m / (theta dt^2) times it): set loadLengthFactor to 100 (the "
            "default: the unit follows the loads' motion over a short step) or lower the tolerance by %.1g or "
            "more (docs/formulation.md, \"Scaling\")"
            % (label, O.iter, O.dt, opts["tolerance"], opts["loadLengthFactor"], resolution,
               resolution / FORCE_RESOLUTION_WARNING),
            ShortStepWarning, stacklevel=2)
    if not solved:  # O.iter stays: the retry follows on from lastIter as this step did
        _rearm(O, label)
        raise StepError(
            "gcd step at iter %d did not converge: status '%s' after %d iterations, residual %.3g "
            "(tolerance %g); no body was moved. gcd.info(%r) has the diagnostics."
            % (O.iter, d["status"], d["iterations"], d["residual"], json.loads(key)["tolerance"], label), d)
    s.lastIter = O.iter
    if s.mirror:  # the active contacts as YADE interactions (YadeStepper::mirror)
        s.stepper.mirror(O)


def mirrorLoop():
    """A dead InteractionLoop with the sphere/wall geometry and FrictPhys functors: YADE needs its
    dispatchers to create interactions, it never runs. Put it after the engine when mirrorInteractions is
    on: O.engines = [gcd.ContactDynamicsEngine(mirrorInteractions=True), gcd.mirrorLoop()]."""
    return wrapper.InteractionLoop([wrapper.Ig2_Sphere_Sphere_ScGeom(), wrapper.Ig2_Wall_Sphere_ScGeom()],
                                   [wrapper.Ip2_FrictMat_FrictMat_FrictPhys()],
                                   [wrapper.Law2_ScGeom_FrictPhys_CundallStrack()], dead=True)


def wallForces(label=_LABEL):
    """Total contact force (fx, fy) on every Wall body after the last step, by body id."""
    return info(label).get("wallForces", {})


def setPlatenForce(O, wallId, force):
    """Makes Wall `wallId` a force-controlled platen: it is freed along its axis (its displacement becomes an
    unknown of every step) and loaded by `force` along the axis (signed, global frame; e.g. +F pushes an
    x-wall towards +x) through a permanent force in O.forces. Call again to change the force."""
    b = O.bodies[wallId]
    axis = b.shape.axis
    b.state.blockedDOFs = "xyz".replace("xyz"[axis], "") + "XYZ"
    f = [0.0, 0.0, 0.0]
    f[axis] = float(force)
    O.forces.setPermF(wallId, tuple(f))


def stepLog(label=_LABEL):
    """One record per step the engine `label` attempted since its session began (a new session starts when
    its settings change or O.iter jumps, e.g. after O.load): iter, time, status ('solved', 'almost solved',
    'stalled', ...), stalled (the solve ended on the stall rule), iterations, final residual, looseGrains (discs
    or spheres touching nothing; also as looseDiscs), substeps, softenedContacts (contacts whose tangential spring
    was softened to release a jammed Coulomb step, releaseJams), reserveContacts and reserveAdded (potential
    contacts kept out of the solves, and those a violated constraint brought in: programReach), seconds (the step's wall time), and the sliding
    rule checked contact by contact on the answer (None for a step that did not solve; of the last substep
    when split): flowRuleResidual (mean radii, weighted by the forces over the largest normal force p_max: the
    largest (p/p_max)|gap' - nu |slip|| + ((mu p - |q|)/p_max)|slip| + max(0, -q slip)/p_max, slip the
    plastic part: slip - elasticSlip), penetration (mean radii: the largest nu |slip| - gap' > 0 of any contact) and
    coneResidual (the largest |q| - mu p > 0 over the largest normal force); nu = min(dilation, mu), mu when
    associated."""
    s = _sessions.get(label)
    return list(s.log) if s is not None else []


def info(label=_LABEL):
    """Diagnostics of the last step of the engine `label` (dict; empty before the first step)."""
    s = _sessions.get(label)
    return s.stepper.info() if s else {}


def contacts(label=_LABEL):
    """Contacts of the last step of the engine `label`: list of dicts with ids, wall, normal, gap, mu, p, q,
    closing, slip, state ('open', 'sticking', 'sliding'), the rolling moment m (acting -m on a, +m on b), the relative
    rolling it opposes and its limit per unit normal force rollingLimit (|m| <= rollingLimit p; 0: rolling free;
    vectors in 3D) and elasticSlip (the tangential spring's part of slip; a vector in 3D)."""
    s = _sessions.get(label)
    return s.stepper.contacts() if s else []


def _canonical(name, value):
    if name == "gravity":
        value = tuple(float(v) for v in value)
        if len(value) not in (2, 3):
            raise ValueError("gravity must have 2 or 3 components, got %r" % (value,))
        return value + (0.0,) * (3 - len(value))
    default = SETTINGS[name]
    if isinstance(default, bool):
        if not isinstance(value, (bool, int)):
            raise TypeError("%s must be a bool, got %r" % (name, value))
        return bool(value)
    if isinstance(default, int):
        if int(value) != value:
            raise TypeError("%s must be an integer, got %r" % (name, value))
        return int(value)
    if isinstance(default, float):
        return float(value)
    return str(value)


class ContactDynamicsEngine(wrapper.PyRunner):
    """gcd in O.engines. Keywords: the keys of gcd.SETTINGS, and label (default 'gcdEngine').

    After each step: iterations, status, residual, potentialContacts, activeContacts, stepTime (the whole
    step: contacts, assembly, solves, in seconds), solveTime (the interior-point solves alone), info(),
    contacts(). A step that does not converge raises StepError (wrapped by YADE in a RuntimeError) and moves
    no body.
    """

    def __init__(self, label=_LABEL, **kwargs):
        unknown = sorted(set(kwargs) - set(SETTINGS))
        if unknown:
            raise TypeError("ContactDynamicsEngine: unknown attribute(s) %s; allowed: %s"
                            % (", ".join(unknown), ", ".join(sorted(SETTINGS))))
        if not (isinstance(label, str) and label.isidentifier()):
            raise ValueError("ContactDynamicsEngine: label %r must be a Python identifier (YADE makes a labelled "
                             "engine a global variable of that name)" % (label,))
        settings = dict(SETTINGS)
        for k, v in kwargs.items():
            settings[k] = _canonical(k, v)
        # updateGlobals off: YADE's default copies the locals of the function that steps the scene into the
        # script's globals before each command (a helper's local `gravity` replaced a script's own); the
        # command needs none of them.
        wrapper.PyRunner.__init__(self, iterPeriod=1, initRun=True, label=label, updateGlobals=False)
        self.__dict__["_settings"] = settings
        self._updateCommand()

    def _updateCommand(self):
        key = json.dumps(self.__dict__["_settings"], sort_keys=True)
        _gcd.YadeStepper(json.loads(key))  # validates every setting now, with a clear ValueError
        self.command = "import gcd.engine as _gcdEngine; _gcdEngine._run(%r, %r)" % (self.label, key)

    def __getattr__(self, name):
        settings = self.__dict__.get("_settings", {})
        if name in settings:
            return settings[name]
        d = info(self.label)
        diagnostics = {"iterations": "iterations", "status": "status", "residual": "residual",
                       "potentialContacts": "potentialContacts", "activeContacts": "activeContacts",
                       "stepTime": "stepSeconds", "solveTime": "solveSeconds"}
        if name in diagnostics:
            return d.get(diagnostics[name])
        raise AttributeError(name)

    def __setattr__(self, name, value):
        if name in SETTINGS:
            old = self.__dict__["_settings"][name]
            self.__dict__["_settings"][name] = _canonical(name, value)
            try:
                self._updateCommand()
            except Exception:
                self.__dict__["_settings"][name] = old
                raise
        else:
            wrapper.PyRunner.__setattr__(self, name, value)

    def info(self):
        return info(self.label)

    def contacts(self):
        return contacts(self.label)
