"""Column collapse with associated and non-associated sliding: the paper's Figs. 7, 8 and 9 (section 5.1).

    /usr/bin/python3 examples/column_nonassociated.py --out DIR [--particles 1500] [--aspect 1.42] [--mu 0.5]
        [--tbar 4] [--steps-list 25 50 100 200] [--dilations -1 0.01] [--snapshot-steps 100]
        [--acceptable-tolerance 1e-4] [--stall-iterations 10] [--max-iterations 50] [--split-almost-solved 2]
        [--seed 1] [--prefix column_nonassoc_]

(or `yade-double -n -x examples/column_nonassociated.py ...`; /usr/bin/python3 needs YADE's py directory and
build/py on PYTHONPATH.) One column (a = h0/L0 = 1.42, ~1,500 discs, d_max/d_min = 2.3, mu = 0.5 on the grains
and the base, smooth wall on the left) is built once and saved; every run restarts from that same assembly
(O.loadTmp), removes the gate and collapses it to t-bar = t/sqrt(h0/g) = 4 in N equal steps, for every
sliding rule of --dilations (negative: associated, the QP; 0 <= nu < mu: non-associated, the LCP) and every N
of --steps-list. Per step it records the final KKT residual, the status, the interior-point iterations, the
fraction of discs touching nothing (looseDiscs / discs: the associated rule's dilation made visible) and the
wall time. A step that does not converge (gcd.StepError) is recorded with its message and ends that run; the
study goes on with the next one.

The engine's acceptance of stalled solves is `--acceptable-tolerance` (engine default 1e-4), after which it
retries a step in halves (`maxSplits`, 3 levels; an almost solved step too, `splitAlmostSolved`, 2). At the
engine defaults (its tangential spring for nu < mu, tangentialCompliance 0.1) every step of the 25- to
400-step runs on the 1,500-disc column is accepted, 94-99 % of them solved to 1e-6 from 50 steps on (72 % at
25). With the rigid rule,
`--tangential-compliance 0`, the LCP stalls above 1e-4 within the first steps and the runs stop there (the
README has the numbers). The paper (4.5, Fig. 9) keeps whatever the LCP reached after 50 iterations:
`--acceptable-tolerance 0.99 --stall-iterations 50` is that reading.

Writes to DIR (names prefixed by --prefix):
  fig7_snapshots.png   both rules side by side at t-bar = 0, 1, 2, 3, 4 (the --snapshot-steps run), Fig. 7
  fig8_deposits.png    final deposits for every N, both rules (discs, coloured by initial layer), Fig. 8
  fig8_profiles.png    surface profiles of the connected deposits, every N, both rules
  fig9_residuals.png   final residual per step at the finest N (log), tolerance 1e-6, non-'solved' steps
                       marked; iterations per step below, Fig. 9
  loose_fraction.png   loose-disc fraction against t-bar, both rules, every N
  runs.pickle          everything the figures need: `--replot --out DIR` (same options) redraws them
  summary.json         per rule and N: runout (L_inf - L0)/L0 and H_inf/L0 (gcd.collapse.runoutAndHeight),
                       iterations mean/max, steps by status, loose fraction, timings, failure if any; and the
                       per-step records
"""
import argparse
import json
import math
import os
import pickle
import sys
import time

import numpy

import yade

import gcd
from gcd import collapse, study

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402

G = 9.81
TMP = "gcdColumnNonassociated"


def parseArgs(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--particles", type=int, default=1500)
    p.add_argument("--aspect", type=float, default=1.42, help="a = h0/L0")
    p.add_argument("--mu", type=float, default=0.5, help="grain and base friction coefficient")
    p.add_argument("--tbar", type=float, default=4.0, help="final t / sqrt(h0/g)")
    p.add_argument("--steps-list", type=int, nargs="+", default=[25, 50, 100, 200])
    p.add_argument("--dilations", type=float, nargs="+", default=[-1.0, 0.01],
                   help="sliding rules: negative = associated (QP), 0 <= nu < mu = non-associated (LCP)")
    p.add_argument("--snapshot-steps", type=int, default=None,
                   help="the run (N) whose snapshots make Fig. 7 (default: 100 if listed, else the largest N)")
    p.add_argument("--snapshot-tbars", type=float, nargs="+", default=[0, 1, 2, 3, 4])
    p.add_argument("--theta", type=float, default=1.0)
    p.add_argument("--seed", type=int, default=1)
    study.addSolverArguments(p)
    p.add_argument("--prefix", default="column_nonassoc_", help="prefix of the figure names")
    p.add_argument("--quiet", action="store_true", help="no line per step")
    p.add_argument("--replot", action="store_true",
                   help="only redraw the figures and summary.json from DIR/runs.pickle of an earlier study")
    return p.parse_args(argv)


def ruleName(nu):
    return "associated (QP)" if nu < 0 else "nu = %g (LCP)" % nu


def ruleKey(nu):
    return "associated" if nu < 0 else "nu=%g" % nu


RULE_COLOURS = ["#1f5fa8", "#d4661f", "#2a9d3a", "#8e44ad", "#555555"]


def runCollapse(O, column, nu, steps, args, label, snapTbars=(), log=print):
    """One collapse from the saved assembly: nu (dilation), `steps` equal steps to args.tbar. Returns a dict
    with the per-step records, the snapshots (t-bar -> (N, 3) array), the final positions and the summary."""
    O.loadTmp(TMP)
    O.bodies.erase(column.gate)
    h0, n = args.h0, len(column.discs)
    tscale = math.sqrt(h0 / G)
    dt = args.tbar * tscale / steps
    O.engines = [gcd.ContactDynamicsEngine(gravity=(0, -G, 0), theta=args.theta, dilation=nu, label=label,
                                           **study.solverSettings(args))]
    O.dt = dt
    snapSteps = {int(round(tb / args.tbar * steps)): tb for tb in snapTbars}
    snaps = {}
    records, failure = [], None
    wall0 = time.time()
    for k in range(steps + 1):
        if k in snapSteps:
            snaps[snapSteps[k]] = collapse.discArrays(O, column.discs)
        if k == steps:
            break
        entry, error, seconds = study.attemptStep(O, label)
        d = gcd.info(label)
        rec = {
            "step": k + 1,
            "tbar": (k + 1) * dt / tscale,
            "status": entry["status"] if entry else "error",
            "stalled": bool(entry["stalled"]) if entry else None,
            "iterations": entry["iterations"] if entry else None,
            "residual": entry["residual"] if entry else None,
            "loose_fraction": (entry["looseDiscs"] / float(n)) if entry and entry["looseDiscs"] is not None
            else None,
            "wall_s": seconds,
            "solve_s": d.get("stepSeconds") if entry else None,
            "active_contacts": d.get("activeContacts") if entry else None,
            "potential_contacts": d.get("potentialContacts") if entry else None,
            "max_overlap": d.get("maxOverlap") if entry else None,
            "substeps": d.get("substeps") if entry else None,
            "softened_contacts": d.get("softenedContacts") if entry else None,
        }
        records.append(rec)
        if error is not None:
            failure = {"step": k + 1, "tbar_before": k * dt / tscale, "status": rec["status"],
                       "iterations": rec["iterations"], "residual": rec["residual"], "message": error}
            log("  %s, %d steps: step %d FAILED (%s); run stopped at t-bar = %.2f"
                % (ruleName(nu), steps, k + 1, error, k * dt / tscale))
            break
        if not args.quiet:
            log("  %-18s N=%3d step %3d t-bar %.2f  %-13s %2d it  res %.1e  loose %.3f  %4d/%4d active  %.3f s"
                % (ruleName(nu), steps, k + 1, rec["tbar"], rec["status"], rec["iterations"], rec["residual"],
                   rec["loose_fraction"], rec["active_contacts"], rec["potential_contacts"], seconds))
    wallTime = time.time() - wall0
    final = collapse.discArrays(O, column.discs)
    runout, height, keep = collapse.runoutAndHeight(O, column)
    profile = collapse.surfaceProfile(final[keep], 2 * column.rMean)
    ok = [r for r in records if r["status"] not in ("error",) and r["iterations"] is not None]
    done = [r for r in records if failure is None or r["step"] < failure["step"]]
    statusCounts = {}
    for r in records:
        statusCounts[r["status"]] = statusCounts.get(r["status"], 0) + 1
    its = [r["iterations"] for r in ok]
    res = [r["residual"] for r in ok if r["residual"] is not None]
    loose = [r["loose_fraction"] for r in done if r["loose_fraction"] is not None]
    walls = [r["wall_s"] for r in records]  # every attempted step, the failed one included
    solves = [r["solve_s"] for r in records if r["solve_s"] is not None]
    summary = {
        "rule": ruleName(nu),
        "dilation": nu,
        "steps": steps,
        "dt_bar": dt / tscale,
        "completed": failure is None,
        "steps_done": len(done),
        "tbar_reached": O.time / tscale,
        "failure": failure,
        "runout": runout,
        "final_height": height,
        "deposit_discs": int(len(keep)),
        "ipm_iterations_mean": float(numpy.mean(its)) if its else None,
        "ipm_iterations_max": int(max(its)) if its else None,
        "status_counts": statusCounts,
        "stalled_steps": sum(1 for r in ok if r["stalled"]),
        "residual_max": max(res) if res else None,
        "residual_median": float(numpy.median(res)) if res else None,
        "steps_above_tolerance_1e-6": sum(1 for x in res if x > 1e-6),
        "loose_fraction_mean": float(numpy.mean(loose)) if loose else None,
        "loose_fraction_max": max(loose) if loose else None,
        "loose_fraction_final": loose[-1] if loose else None,
        "max_overlap_over_rmean": max([r["max_overlap"] for r in done if r["max_overlap"] is not None] or [0.0]),
        "wall_time_s": wallTime,
        "seconds_per_step_mean": float(numpy.mean(walls)) if walls else None,
        "solve_seconds_per_step_mean": float(numpy.mean(solves)) if solves else None,
        "potential_contacts_mean": float(numpy.mean([r["potential_contacts"] for r in done])) if done else None,
        "active_contacts_mean": float(numpy.mean([r["active_contacts"] for r in done])) if done else None,
    }
    return {"summary": summary, "records": records, "snapshots": snaps, "final": final, "keep": keep,
            "profile": profile}


def drawDiscs(ax, d, colours, xmax, ymax, title):
    ax.add_collection(PatchCollection([Circle((x, y), r) for x, y, r in d], facecolor=colours, edgecolor="none"))
    ax.plot([0, xmax], [0, 0], "k-", lw=0.8)
    ax.plot([0, 0], [0, ymax], "k-", lw=0.8)
    ax.set_xlim(-0.02 * xmax, xmax)
    ax.set_ylim(-0.03 * ymax, ymax)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(title, fontsize=8)


def figure7(path, runs, dilations, nSnap, tbars, colours, xmax, ymax, args):
    fig, axes = plt.subplots(len(tbars), len(dilations), squeeze=False,
                             figsize=(6.0 * len(dilations), 0.5 + len(tbars) * (6.0 * ymax / xmax + 0.35)))
    for j, nu in enumerate(dilations):
        run = runs.get((nu, nSnap))
        for i, tb in enumerate(tbars):
            ax = axes[i][j]
            if run is None or tb not in run["snapshots"]:
                ax.set_axis_off()
                ax.set_title("%s, t-bar = %g: not reached" % (ruleName(nu), tb), fontsize=8)
                continue
            drawDiscs(ax, run["snapshots"][tb], colours, xmax, ymax, "%s, t-bar = %g" % (ruleName(nu), tb))
    fig.suptitle("Fig. 7: collapse, a = %.2f, mu = %g, dt-bar = %.3g (%d steps)"
                 % (args.a, args.mu, args.tbar / nSnap, nSnap), fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def figure8(path, runs, dilations, stepsList, colours, xmax, ymax, args):
    fig, axes = plt.subplots(len(stepsList), len(dilations), squeeze=False,
                             figsize=(6.0 * len(dilations), 0.5 + len(stepsList) * (6.0 * ymax / xmax + 0.35)))
    for j, nu in enumerate(dilations):
        for i, n in enumerate(stepsList):
            run = runs.get((nu, n))
            ax = axes[i][j]
            if run is None:
                ax.set_axis_off()
                continue
            s = run["summary"]
            if s["completed"]:
                title = "%s, %d steps: runout %.2f, H/L0 %.2f" % (ruleName(nu), n, s["runout"], s["final_height"])
            else:
                title = "%s, %d steps: FAILED at step %d (t-bar %.2f)" % (ruleName(nu), n, s["failure"]["step"],
                                                                      s["tbar_reached"])
            drawDiscs(ax, run["final"], colours, xmax, ymax, title)
    fig.suptitle("Fig. 8: deposits at t-bar = %g (a = %.2f, mu = %g)" % (args.tbar, args.a, args.mu), fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def figure8Profiles(path, runs, dilations, stepsList, L0, args):
    fig, axes = plt.subplots(1, len(stepsList), squeeze=False, figsize=(3.2 * len(stepsList), 3.0), sharey=True)
    for i, n in enumerate(stepsList):
        ax = axes[0][i]
        for j, nu in enumerate(dilations):
            run = runs.get((nu, n))
            if run is None or not run["profile"]:
                continue
            x = numpy.array([p[0] for p in run["profile"]]) / L0
            h = numpy.array([p[1] for p in run["profile"]]) / L0
            style = "-" if run["summary"]["completed"] else ":"
            ax.plot(x, h, style, color=RULE_COLOURS[j % len(RULE_COLOURS)], lw=1.2,
                    label=ruleName(nu) + ("" if run["summary"]["completed"] else " (failed)"))
        ax.set_title("%d steps (dt-bar = %.3g)" % (n, args.tbar / n), fontsize=9)
        ax.set_xlabel("x / L0")
        ax.grid(True, alpha=0.4)
        if i == 0:
            ax.set_ylabel("surface height / L0")
            ax.legend(fontsize=7)
    fig.suptitle("surface profiles of the connected deposit at t-bar = %g" % args.tbar, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def figure9(path, runs, dilations, nFine, args):
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7.5, 6.0), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    for j, nu in enumerate(dilations):
        run = runs.get((nu, nFine))
        if run is None:
            continue
        c = RULE_COLOURS[j % len(RULE_COLOURS)]
        recs = [r for r in run["records"] if r["residual"] is not None]
        steps = [r["step"] for r in recs]
        a1.semilogy(steps, [max(r["residual"], 1e-16) for r in recs], ".-", color=c, lw=0.6, ms=3, label=ruleName(nu))
        bad = [r for r in recs if r["status"] != "solved"]
        if bad:
            a1.semilogy([r["step"] for r in bad], [max(r["residual"], 1e-16) for r in bad], "x", color=c, ms=6,
                        mew=1.3, label="%s: not 'solved' (%d)" % (ruleName(nu), len(bad)))
        fail = run["summary"]["failure"]
        if fail is not None and fail["residual"] is not None:
            a1.semilogy([fail["step"]], [fail["residual"]], "o", mfc="none", mec="k", ms=10,
                        label="%s: failed step %d" % (ruleName(nu), fail["step"]))
        a2.plot(steps, [r["iterations"] for r in recs], ".-", color=c, lw=0.6, ms=3, label=ruleName(nu))
    a1.axhline(1e-6, color="k", ls="--", lw=1, label="tolerance 1e-6")
    acc = args.acceptableTolerance
    a1.axhline(acc, color="grey", ls=":", lw=1, label="acceptable %g" % acc)
    a1.set_ylabel("final KKT residual of the step")
    a1.set_title("Fig. 9: residual per step, %d steps (dt-bar = %.3g), a = %.2f" % (nFine, args.tbar / nFine, args.a),
                 fontsize=9)
    a1.grid(True, which="both", alpha=0.3)
    a1.legend(fontsize=7, loc="best")
    a2.set_xlabel("step")
    a2.set_ylabel("IPM iterations")
    a2.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def figureLoose(path, runs, dilations, stepsList, args, particles):
    """Loose-disc fraction against t-bar: linear (top) and logarithmic (bottom, zero drawn at 0.5 / discs)."""
    fig, axes = plt.subplots(2, 1, figsize=(7.5, 6.5), sharex=True)
    styles = ["-", "--", "-.", ":", (0, (3, 1, 1, 1))]
    floor = 0.5 / particles
    for j, nu in enumerate(dilations):
        for i, n in enumerate(stepsList):
            run = runs.get((nu, n))
            if run is None:
                continue
            recs = [r for r in run["records"] if r["loose_fraction"] is not None]
            tb = [r["tbar"] for r in recs]
            lf = [r["loose_fraction"] for r in recs]
            kw = dict(linestyle=styles[i % len(styles)], color=RULE_COLOURS[j % len(RULE_COLOURS)], lw=1.0,
                      label="%s, %d steps (mean %.4f)" % (ruleName(nu), n, numpy.mean(lf) if lf else float("nan")))
            axes[0].plot(tb, lf, **kw)
            axes[1].semilogy(tb, [max(x, floor) for x in lf], **kw)
    axes[0].set_ylabel("loose discs / discs")
    axes[0].set_title("discs without a loaded contact at the end of each step (a = %.2f, mu = %g, %d discs)"
                      % (args.a, args.mu, particles), fontsize=9)
    axes[0].legend(fontsize=7, ncol=2)
    axes[1].set_ylabel("loose discs / discs (log; 0 drawn at 0.5/N)")
    axes[1].set_xlabel("t-bar = t / sqrt(h0/g)")
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv):
    args = parseArgs(argv)
    os.makedirs(args.out, exist_ok=True)
    stepsList = list(dict.fromkeys(args.steps_list))
    dilations = list(dict.fromkeys(args.dilations))
    nSnap = args.snapshot_steps or (100 if 100 in stepsList else max(stepsList))
    if nSnap not in stepsList:
        stepsList.append(nSnap)
    nFine = max(stepsList)
    snapTbars = [tb for tb in args.snapshot_tbars if 0 <= tb <= args.tbar]

    if args.replot:
        with open(os.path.join(args.out, "runs.pickle"), "rb") as f:
            saved = pickle.load(f)
        report(args, saved["runs"], saved["meta"], dilations, stepsList, nSnap, nFine, snapTbars)
        return
    O = yade.wrapper.Omega()
    t0 = time.time()
    column = collapse.buildColumn(O, particles=args.particles, aspect=args.aspect, mu=args.mu, seed=args.seed)
    prepSeconds = time.time() - t0
    args.h0 = column.height(O)
    args.a = args.h0 / column.width
    L0 = column.width
    porosity0 = collapse.columnPorosity(O, column)
    O.saveTmp(TMP)
    y0 = collapse.discArrays(O, column.discs)[:, 1]
    layers = (y0 / args.h0 * 8).astype(int) % 2
    colours = [("#c0392b" if k else "#f4d03f") for k in layers]
    initial = collapse.discArrays(O, column.discs)
    runs = {}
    study0 = time.time()
    for n in stepsList:
        for j, nu in enumerate(dilations):
            label = "col_%s_%d" % (ruleKey(nu).replace("=", "").replace(".", "p"), n)
            print("run: %s, %d steps (dt-bar = %.3g)" % (ruleName(nu), n, args.tbar / n), flush=True)
            run = runCollapse(O, column, nu, n, args, label, snapTbars if n == nSnap else (),
                              log=lambda s: print(s, flush=True))
            start = run["snapshots"].get(0)
            if start is not None:  # every run starts from the very same assembly
                run["summary"]["initial_max_deviation"] = float(numpy.abs(start - initial).max())
            s = run["summary"]
            print("  -> %s, %d steps: %s, runout %.3f, H/L0 %.3f, iterations %s mean / %s max, statuses %s, "
                  "loose mean %s, %.1f s (%.3f s/step)"
                  % (s["rule"], n, "completed" if s["completed"] else "FAILED at step %d" % s["failure"]["step"],
                     s["runout"], s["final_height"],
                     "%.1f" % s["ipm_iterations_mean"] if s["ipm_iterations_mean"] is not None else "-",
                     s["ipm_iterations_max"], s["status_counts"],
                     "%.4f" % s["loose_fraction_mean"] if s["loose_fraction_mean"] is not None else "-",
                     s["wall_time_s"], s["seconds_per_step_mean"] or 0.0), flush=True)
            runs[(nu, n)] = run
    studySeconds = time.time() - study0
    meta = {"particles": len(column.discs), "a": args.a, "h0": args.h0, "L0": L0, "rMean": column.rMean,
            "porosity0": porosity0, "colours": colours, "prepSeconds": prepSeconds, "studySeconds": studySeconds,
            "engineSettings": dict(gcd.SETTINGS, **study.solverSettings(args))}
    with open(os.path.join(args.out, "runs.pickle"), "wb") as f:
        pickle.dump({"runs": runs, "meta": meta}, f)
    report(args, runs, meta, dilations, stepsList, nSnap, nFine, snapTbars)


def report(args, runs, meta, dilations, stepsList, nSnap, nFine, snapTbars):
    """Figures, summary.json and the closing table, from the runs of the study."""
    args.a, args.h0 = meta["a"], meta["h0"]
    args.acceptableTolerance = meta["engineSettings"]["acceptableTolerance"]
    L0, colours, porosity0 = meta["L0"], meta["colours"], meta["porosity0"]
    prepSeconds, studySeconds = meta["prepSeconds"], meta["studySeconds"]
    ymax = 1.05 * args.h0
    # Plots reach 15 % beyond the farthest connected-deposit front (grains that rolled away further are cut).
    xmax = 1.15 * L0 * max([2.0] + [1.0 + r["summary"]["runout"] for r in runs.values()])

    for r in runs.values():  # the loose fraction is spiky for the LCP: its median next to the mean
        lf = [x["loose_fraction"] for x in r["records"] if x["loose_fraction"] is not None and x["status"] != "error"]
        r["summary"]["loose_fraction_median"] = float(numpy.median(lf)) if lf else None
    pre = os.path.join(args.out, args.prefix)
    figure7(pre + "fig7_snapshots.png", runs, dilations, nSnap, snapTbars, colours, xmax, ymax, args)
    figure8(pre + "fig8_deposits.png", runs, dilations, sorted(set(args.steps_list)), colours, xmax, ymax, args)
    figure8Profiles(pre + "fig8_profiles.png", runs, dilations, sorted(set(args.steps_list)), L0, args)
    figure9(pre + "fig9_residuals.png", runs, dilations, nFine, args)
    figureLoose(pre + "loose_fraction.png", runs, dilations, sorted(set(args.steps_list)), args, meta["particles"])

    summary = {
        "particles": meta["particles"],
        "aspect_ratio": args.a,
        "L0_m": L0,
        "h0_m": args.h0,
        "L0_over_mean_diameter": L0 / (2 * meta["rMean"]),
        "mu": args.mu,
        "theta": args.theta,
        "tbar": args.tbar,
        "seed": args.seed,
        "initial_porosity": porosity0,
        "engine_settings": meta["engineSettings"],
        "preparation_time_s": prepSeconds,
        "study_wall_time_s": studySeconds,
        "runs": [runs[(nu, n)]["summary"] for n in stepsList for nu in dilations],
        "table": {ruleKey(nu): {str(n): {k: runs[(nu, n)]["summary"][k] for k in
                                          ("runout", "final_height", "completed", "ipm_iterations_mean",
                                           "ipm_iterations_max", "status_counts", "loose_fraction_mean",
                                           "loose_fraction_median", "residual_max", "residual_median",
                                           "seconds_per_step_mean", "wall_time_s")}
                                 for n in stepsList} for nu in dilations},
        "records": {"%s/%d" % (ruleKey(nu), n): runs[(nu, n)]["records"] for n in stepsList for nu in dilations},
    }
    with open(os.path.join(args.out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
    print("study: %d runs in %.1f s; figures and summary.json in %s" % (len(runs), studySeconds, args.out), flush=True)
    for nu in dilations:
        for n in stepsList:
            s = runs[(nu, n)]["summary"]
            print("  %-18s %4d steps  %-9s runout %.3f  H/L0 %.3f  it %s/%s  %s  loose %s  %.3f s/step"
                  % (s["rule"], n, "ok" if s["completed"] else "FAILED@%d" % s["failure"]["step"], s["runout"],
                     s["final_height"], "%.1f" % s["ipm_iterations_mean"] if s["ipm_iterations_mean"] else "-",
                     s["ipm_iterations_max"], s["status_counts"],
                     "%.4f" % s["loose_fraction_mean"] if s["loose_fraction_mean"] is not None else "-",
                     s["seconds_per_step_mean"] or 0.0), flush=True)


main(sys.argv[1:])
