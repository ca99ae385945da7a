"""Helpers shared by the comparison examples (examples/*_nonassociated.py, examples/lube_runout.py): the
engine's solver options on the command line, one recorded step, and the gcd message of a step that failed
inside YADE."""
import time

from . import engine

#: Command-line option -> engine attribute, for the solver settings the studies expose.
SOLVER_OPTIONS = (("acceptable_tolerance", "acceptableTolerance", float),
                  ("stall_iterations", "stallIterations", int),
                  ("max_iterations", "maxIterations", int),
                  ("tangential_compliance", "tangentialCompliance", float),
                  ("load_length_factor", "loadLengthFactor", float),
                  ("rolling_resistance", "rollingResistance", float),
                  ("split_almost_solved", "splitAlmostSolved", int),
                  ("halves_after_split", "halvesAfterSplit", int),
                  ("release_jams", "releaseJams", int),
                  ("centrality_correctors", "centralityCorrectors", int),
                  ("reach_factor", "reachFactor", float),
                  ("absolute_reach", "absoluteReach", float),
                  ("program_reach", "programReach", float),
                  ("export_problem", "exportProblem", str))


def addSolverArguments(parser):
    """--acceptable-tolerance, --stall-iterations, --max-iterations, --tangential-compliance, --load-length-factor,
    --rolling-resistance,
    --split-almost-solved, --halves-after-split, --release-jams, --centrality-correctors, --reach-factor, --absolute-reach, --program-reach, --export-problem (default:
    the engine's; --tangential-compliance 0 is the rigid rule; --rolling-resistance ETA replaces the materials'
    rolling resistance; --split-almost-solved 0 accepts almost solved steps as they are; --release-jams 0 keeps every spring as set; --export-problem DIR
    writes every solve's program there, for gcd-solve)."""
    for dest, attribute, kind in SOLVER_OPTIONS:
        parser.add_argument("--" + dest.replace("_", "-"), type=kind, default=None,
                            help="engine %s (default: gcd's)" % attribute)


def solverSettings(args):
    """The engine keywords of the solver options that were given."""
    return {attribute: getattr(args, dest) for dest, attribute, _ in SOLVER_OPTIONS
            if getattr(args, dest) is not None}


def stepErrorMessage(exc):
    """The gcd message of a failed step. YADE wraps the engine's StepError in a RuntimeError ('PyRunner
    error ... ERROR:' then the message): the first line after ERROR:, else the first line."""
    lines = [ln.strip() for ln in str(exc).splitlines()]
    for k, ln in enumerate(lines):
        if ln.startswith("ERROR:"):
            rest = [x for x in [ln[len("ERROR:"):].strip()] + lines[k + 1:] if x]
            if rest:
                return rest[0]
    return lines[0] if lines and lines[0] else type(exc).__name__


def attemptStep(O, label):
    """O.step() with the gcd engine `label`. Returns (entry, error, seconds): the step's gcd.stepLog record
    (None if the step failed before the solver ran), the gcd message if it failed (else None), and the
    wall time."""
    iteration = O.iter
    t0 = time.time()
    error = None
    try:
        O.step()
    except RuntimeError as e:  # gcd.StepError, wrapped by YADE
        error = stepErrorMessage(e)
    seconds = time.time() - t0
    log = engine.stepLog(label)
    entry = log[-1] if log and log[-1]["iter"] == iteration else None
    return entry, error, seconds
