#!/usr/bin/env python3
"""Engines compared on the same scenes: the column of examples/column_collapse.py, each step taken from the
same state by every engine configuration given, the run continuing with the first one's answer.

    OMP_NUM_THREADS=1 PYTHONPATH=build/py:/usr/lib/x86_64-linux-gnu/yade-double/py \\
        /usr/bin/python3 bench/lockstep.py [--particles 1500] [--steps 25 50 100] [--seed 1] \\
        [--configs '{"dilation": 0}' '{"dilation": -1}']

A whole run of each rule compares two different evolutions of the column (a Coulomb column spreads further
than an associated one, and its later scenes cost either rule more); here the second and later engines are
measured on the first one's scenes. Each engine keeps its own session, as in a run of its own: its tangential
springs remember its own last answer, its workspaces are kept (the first engine's run is the plain run of
that engine, step for step). Prints one JSON line per step count with, per configuration, the steps,
interior-point iterations, the engine's step seconds (info()["stepSeconds"], summed), the statuses and the
steps taken in substeps, and `cost_ratio`: each configuration's seconds over the last one's. The engines run
interleaved in one process, so their seconds compare on a shared machine. Not a test: its figures go into
issue notes and the README.
"""
import argparse
import json
import math

import yade
import yade.wrapper
from yade import Vector3

import gcd
import gcd.engine
from gcd import collapse

G = 9.81


def lockstep(particles, steps, seed, configs, aspect=1.42, mu=0.5, tbar=4.0):
    """Runs the column for `steps` equal steps to t-bar = `tbar` with every configuration (engine keywords)
    from the same states; returns (totals per configuration, final positions of the run)."""
    O = yade.wrapper.Omega()
    column = collapse.buildColumn(O, particles=particles, aspect=aspect, mu=mu, seed=seed, verbose=False)
    O.bodies.erase(column.gate)
    O.dt = tbar * math.sqrt(column.height(O) / G) / steps
    ids = [b.id for b in O.bodies if b.dynamic]
    labels = ["lockstep%d" % k for k in range(len(configs))]
    for label in labels:  # a new run: no session of an earlier run (its springs) goes on into this one
        gcd.engine._sessions.pop(label, None)
    engines = [gcd.ContactDynamicsEngine(gravity=(0, -G, 0), label=label, **config)
               for label, config in zip(labels, configs)]
    totals = [dict(steps=0, iterations=0, seconds=0.0, solved=0, almost_solved=0, failed=0, split=0)
              for _ in configs]

    def state():
        return [(Vector3(O.bodies[i].state.pos), Vector3(O.bodies[i].state.vel), O.bodies[i].state.ori,
                 Vector3(O.bodies[i].state.angVel)) for i in ids]

    def restore(s):
        for i, (p, v, o, w) in zip(ids, s):
            b = O.bodies[i]
            b.state.pos, b.state.vel, b.state.ori, b.state.angVel = p, v, o, w

    for _ in range(steps):
        start = state()
        for k in reversed(range(len(configs))):  # the first configuration last: its answer goes on
            restore(start)
            O.engines = [engines[k]]
            session = gcd.engine._sessions.get(labels[k])
            if session is not None and session.lastIter is not None:
                # O.iter advances once per engine: let each engine's own run follow on (the engine drops its
                # springs and workspaces when O.iter jumps, as after O.loadTmp).
                session.lastIter = O.iter - 1
            t = totals[k]
            t["steps"] += 1
            try:
                O.step()
            except RuntimeError:
                t["failed"] += 1
                continue
            entry = gcd.stepLog(labels[k])[-1]
            t["iterations"] += entry["iterations"]
            t["seconds"] += entry["seconds"] or 0.0
            t["solved" if entry["status"] == "solved" else "almost_solved"] += 1
            t["split"] += entry["substeps"] > 1
    final = [tuple(O.bodies[i].state.pos) for i in ids]
    return totals, final


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--particles", type=int, default=1500)
    p.add_argument("--steps", type=int, nargs="+", default=[25, 50, 100])
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--configs", nargs="+", default=['{"dilation": 0}', '{"dilation": -1}'])
    args = p.parse_args(argv)
    configs = [json.loads(c) for c in args.configs]
    for steps in args.steps:
        totals, _ = lockstep(args.particles, steps, args.seed, configs)
        last = totals[-1]["seconds"]
        for t in totals:
            t["cost_ratio"] = t["seconds"] / last if last > 0 else None
        print(json.dumps({"particles": args.particles, "steps": steps, "seed": args.seed, "configs": configs,
                          "totals": totals}), flush=True)


if __name__ == "__main__":
    main()
