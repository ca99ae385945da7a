#!/usr/bin/env python3
"""The YADE side of a gcd step: the seconds the engine spends reading the bodies from YADE's Python API and
writing them back, against the whole step, on the column of examples/column_collapse.py at several sizes.

    OMP_NUM_THREADS=1 PYTHONPATH=build/py:/usr/lib/x86_64-linux-gnu/yade-double/py \\
        /usr/bin/python3 bench/yade_io.py [--particles N ...] [--steps K] [--mirror]

The column is deposited (no settling steps: the bodies are what is measured) and released; K steps of the
engine at the defaults (associated rule). Prints one JSON line per size with the means over the steps of
read_seconds, write_seconds (engine.info()), step_seconds (the core step: contacts, assembly, solve),
io_fraction = (read + write) / (read + step + write), and with --mirror the seconds of mirrorInteractions
(the active contacts as YADE interactions, engine.info()'s mirrorSeconds) per step; the *_min fields are the least over the steps (the
figure to compare on a shared machine). Not a test: its figures go into issue notes.
"""
import argparse
import json
import math
import sys

import yade
import yade.wrapper

import gcd
from gcd import collapse


def measure(particles, steps, mirror):
    O = yade.wrapper.Omega()
    column = collapse.buildColumn(O, particles=particles, settleSteps=0, verbose=False)
    O.bodies.erase(column.gate)
    engine = gcd.ContactDynamicsEngine(gravity=(0, -9.81, 0), mirrorInteractions=mirror)
    O.engines = [engine, gcd.mirrorLoop()] if mirror else [engine]
    h0 = column.height(O)
    O.dt = 4.0 * math.sqrt(h0 / 9.81) / 100
    read, write, step, mirrored, iterations = [], [], [], [], []
    for _ in range(steps):
        O.step()
        d = engine.info()
        read.append(d["readSeconds"])
        write.append(d["writeSeconds"])
        step.append(d["stepSeconds"])
        iterations.append(d["iterations"])
        mirrored.append(d["mirrorSeconds"])

    def mean(v):
        return sum(v) / len(v)

    line = {"particles": particles, "steps": steps, "iterations": mean(iterations),
            "read_seconds": mean(read), "write_seconds": mean(write), "step_seconds": mean(step),
            "io_fraction": (mean(read) + mean(write)) / (mean(read) + mean(write) + mean(step)),
            "read_us_per_body": 1e6 * mean(read) / particles, "write_us_per_body": 1e6 * mean(write) / particles,
            "read_seconds_min": min(read), "write_seconds_min": min(write)}
    if mirror:
        line["mirror_seconds"] = mean(mirrored)
        line["mirror_seconds_min"] = min(mirrored)
    return line


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--particles", type=int, nargs="+", default=[1500, 26000, 100000])
    p.add_argument("--steps", type=int, default=2)
    p.add_argument("--mirror", action="store_true", help="also mirror the contacts as YADE interactions")
    args = p.parse_args(argv)
    for n in args.particles:
        print(json.dumps(measure(n, args.steps, args.mirror)), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
