"""Run-out and final height of collapsing columns against aspect ratio, with Lube et al.'s 2D fits.

    /usr/bin/python3 examples/lube_runout.py --out DIR [--aspects 0.5 1 1.42 2 4] [--dilations -1 0.01] [--etas 0 0.2]
        [--particles 1500] [--mu 0.5] [--dtbar 0.02 | --steps N] [--tbar-base 4 --tbar-per-aspect 1]
        [--max-extension 1.0] [--acceptable-tolerance 1e-4] [--prefix lube_]

(or `yade-double -n -x examples/lube_runout.py ...`.) For every aspect ratio a = h0/L0 one column of about
--particles discs (d_max/d_min = 2.3, mu on grains and base, smooth left wall; at least --min-width-grains mean
diameters across L0) is built and saved, and collapsed from that same assembly with every sliding rule of
--dilations (negative: associated, the QP; 0 <= nu < mu: the LCP), each with every rolling resistance of --etas
(0: rolling free; eta > 0: a rolling moment up to eta r p per contact, docs/formulation.md), to t-bar = t/sqrt(h0/g) = tbar-base +
tbar-per-aspect * a (taller columns take longer) in steps of --dtbar (or --steps steps). The run is then checked
for rest: the run-out change over the last 10 % of the time must be below --settle-runout (1 %) and the fastest
disc of the connected deposit below --settle-speed (0.05) times sqrt(g h0); if not, it goes on in chunks of 25 %
of its t-bar, up to --max-extension times more. Both measures are reported whatever the outcome. A step that
does not converge (gcd.StepError) is recorded and ends that run. At the engine's defaults (with its tangential
spring for nu < mu) every run of the figure in docs/figures completes; with the rigid rule,
`--tangential-compliance 0`, the LCP stalls above acceptableTolerance on the first steps of a 1,500-disc
column and the runs stop there. The paper's reading (4.5, Fig. 9: keep the iterate reached after 50
iterations) is `--acceptable-tolerance 0.99 --stall-iterations 50`.

Lube, Huppert, Sparks & Freundt (2005), Phys. Rev. E 72, 041301 (2D columns):
  (L_inf - L0)/L0 = 1.2 a for a < 1.8,  1.9 a^(2/3) for a > 2.8;  H_inf/L0 = a for a < 1.15,  a^(2/5) above.

Writes to DIR: <prefix>runout_height.png (two log-log panels: run-out and H_inf/L0 against a, every rule, the
fits), <prefix>profiles.png (final surface profiles), summary.json (`cases`: aspect_ratio, eta, dilation,
runout, final_height, lube_runout (the fit that applies: 1.2 a below a = 2.3, the middle of Lube's transition,
1.9 a^(2/3) above), lube_final_height per run; `aspects`: everything measured), runs.pickle (`--replot`
redraws from it).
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

G = 9.81
TMP = "gcdLubeRunout"
RULE_COLOURS = ["#1f5fa8", "#d4661f", "#2a9d3a", "#8e44ad", "#555555"]
RULE_MARKERS = ["o", "s", "^", "D", "v"]


def parseArgs(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", required=True)
    p.add_argument("--aspects", type=float, nargs="+", default=[0.5, 1.0, 1.42, 2.0, 4.0])
    p.add_argument("--dilations", type=float, nargs="+", default=[-1.0, 0.01])
    p.add_argument("--etas", type=float, nargs="+", default=[0.0], help="rolling resistances (engine rollingResistance)")
    p.add_argument("--particles", type=int, default=1500)
    p.add_argument("--min-width-grains", type=float, default=12.0,
                   help="more discs if L0 would be fewer mean diameters than this")
    p.add_argument("--mu", type=float, default=0.5)
    p.add_argument("--dtbar", type=float, default=0.04, help="dt / sqrt(h0/g)")
    p.add_argument("--steps", type=int, default=None, help="steps to the target t-bar (overrides --dtbar)")
    p.add_argument("--tbar-base", type=float, default=4.0)
    p.add_argument("--tbar-per-aspect", type=float, default=1.0)
    p.add_argument("--max-extension", type=float, default=1.0,
                   help="if not at rest, go on by up to this fraction of the target t-bar (0: never)")
    p.add_argument("--settle-runout", type=float, default=0.01, help="max relative run-out change, last 10%% of t")
    p.add_argument("--settle-speed", type=float, default=0.05, help="max deposit disc speed / sqrt(g h0)")
    p.add_argument("--theta", type=float, default=1.0)
    p.add_argument("--seed", type=int, default=1)
    study.addSolverArguments(p)
    p.add_argument("--prefix", default="lube_")
    p.add_argument("--verbose", action="store_true", help="a line per step")
    p.add_argument("--replot", action="store_true", help="only redraw figures and summary.json from DIR/runs.pickle")
    p.add_argument("--merge", nargs="+", metavar="STUDY", default=None,
                   help="only redraw into DIR from the runs.pickle of these study directories (the same aspects and "
                        "seed, e.g. one per --etas value run in parallel): every rule of each, in one figure")
    return p.parse_args(argv)


def ruleName(rule):
    nu, eta = rule
    name = "associated" if nu < 0 else "nu = %g" % nu
    return name + (", eta = %g" % eta if eta > 0 else (" (QP)" if nu < 0 else " (LCP)"))


def ruleKey(rule):
    nu, eta = rule
    return ("associated" if nu < 0 else "nu=%g" % nu) + (",eta=%g" % eta if eta > 0 else "")


def lubeFit(a):
    """The Lube et al. 2005 run-out fit that applies at a: 1.2 a below the middle of their transition
    (1.8 < a < 2.8), 1.9 a^(2/3) above it."""
    small, large = lubeRunout(a)
    return small if a < 2.3 else large


def lubeRunout(a):
    """Lube et al. 2005 (2D): (fit for a < 1.8, fit for a > 2.8)."""
    return 1.2 * a, 1.9 * a ** (2.0 / 3.0)


def lubeHeight(a):
    return a if a < 1.15 else a ** 0.4


def particlesFor(a, args, rMean=1e-3, sizeRatio=2.3, porosity=0.18):
    """--particles, or more if L0 would be narrower than --min-width-grains mean diameters."""
    _, _, meanR2 = collapse.radiusRange(rMean, sizeRatio)
    perDisc = math.pi * meanR2 / (1.0 - porosity)
    width = args.min_width_grains * 2 * rMean
    need = int(math.ceil(a * width * width / perDisc))
    return max(args.particles, need)


def depositState(O, column, h0):
    """(runout, H/L0, max and mean speed of the connected deposit's discs over sqrt(g h0), deposit indices)."""
    runout, height, keep = collapse.runoutAndHeight(O, column)
    speeds = numpy.array([O.bodies[column.discs[i]].state.vel.norm() for i in keep])
    v0 = math.sqrt(G * h0)
    return runout, height, float(speeds.max()) / v0, float(speeds.mean()) / v0, keep


def runOne(O, column, rule, h0, tbarTarget, steps, args, label):
    nu, eta = rule
    O.loadTmp(TMP)
    O.bodies.erase(column.gate)
    tscale = math.sqrt(h0 / G)
    dt = tbarTarget * tscale / steps
    settings = dict(study.solverSettings(args), rollingResistance=eta)
    O.engines = [gcd.ContactDynamicsEngine(gravity=(0, -G, 0), theta=args.theta, dilation=nu, label=label,
                                           **settings)]
    O.dt = dt
    n = len(column.discs)
    every = max(1, int(round(0.025 * steps)))
    trace = [(0.0, 0.0)]  # (t-bar, runout)
    records, failure = [], None
    maxSteps = steps + int(round(args.max_extension * steps))
    chunk = max(1, int(round(0.25 * steps)))
    goal = steps
    wall0 = time.time()
    k = 0
    settle = None
    while True:
        while k < goal:
            entry, error, seconds = study.attemptStep(O, label)
            d = gcd.info(label)
            rec = {"step": k + 1, "tbar": (k + 1) * dt / tscale,
                   "status": entry["status"] if entry else "error",
                   "iterations": entry["iterations"] if entry else None,
                   "residual": entry["residual"] if entry else None,
                   "loose_fraction": entry["looseDiscs"] / float(n) if entry and entry["looseDiscs"] is not None
                   else None,
                   "wall_s": seconds, "solve_s": d.get("stepSeconds") if entry else None}
            records.append(rec)
            if error is not None:
                failure = {"step": k + 1, "tbar_before": k * dt / tscale, "status": rec["status"],
                           "iterations": rec["iterations"], "residual": rec["residual"], "message": error}
                print("    step %d FAILED (%s): run stopped at t-bar = %.2f" % (k + 1, error, k * dt / tscale),
                      flush=True)
                break
            k += 1
            if args.verbose:
                print("    step %4d t-bar %.2f %-13s %2d it res %.1e %.3f s" % (k, rec["tbar"], rec["status"],
                      rec["iterations"], rec["residual"], seconds), flush=True)
            if k % every == 0 or k == goal:
                trace.append((k * dt / tscale, float(collapse.runoutAndHeight(O, column)[0])))
        if failure is not None:
            break
        runout, height, vmax, vmean, keep = depositState(O, column, h0)
        tEnd = k * dt / tscale
        tb = numpy.array([p[0] for p in trace])
        ro = numpy.array([p[1] for p in trace])
        r90 = float(numpy.interp(0.9 * tEnd, tb, ro))
        change = float(abs(runout - r90) / max(abs(runout), 1e-12))
        settled = bool(change < args.settle_runout and vmax < args.settle_speed)
        settle = {"tbar_end": tEnd, "runout_change_last_10pct": change, "runout_at_90pct": r90,
                  "max_speed_over_sqrt_gh0": vmax, "mean_speed_over_sqrt_gh0": vmean, "settled": settled,
                  "runout_settled": bool(change < args.settle_runout),
                  "speed_settled": bool(vmax < args.settle_speed)}
        if settled or k >= maxSteps:
            break
        goal = min(maxSteps, k + chunk)
        print("    not at rest at t-bar %.2f (run-out change %.2f %% over the last 10 %% of t, max speed %.3f "
              "sqrt(g h0)): going on to t-bar %.2f" % (tEnd, 100 * change, vmax, goal * dt / tscale), flush=True)
    wallTime = time.time() - wall0
    runout, height, vmax, vmean, keep = depositState(O, column, h0)
    final = collapse.discArrays(O, column.discs)
    profile = collapse.surfaceProfile(final[keep], 2 * column.rMean)
    ok = [r for r in records if r["iterations"] is not None]
    its = [r["iterations"] for r in ok]
    res = [r["residual"] for r in ok]
    counts = {}
    for r in records:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    loose = [r["loose_fraction"] for r in records if r["loose_fraction"] is not None and r["status"] != "error"]
    summary = {
        "rule": ruleName(rule), "dilation": nu, "eta": eta, "completed": failure is None, "failure": failure,
        "steps_planned": steps, "steps_done": k, "dt_bar": dt / tscale, "tbar_target": tbarTarget,
        "tbar_reached": O.time / tscale,
        "runout": float(runout), "final_height": float(height), "deposit_discs": int(len(keep)),
        "settle": settle if failure is None else None,
        "max_speed_over_sqrt_gh0_final": vmax,
        "ipm_iterations_mean": float(numpy.mean(its)) if its else None,
        "ipm_iterations_max": int(max(its)) if its else None,
        "status_counts": counts,
        "residual_max": max(res) if res else None,
        "loose_fraction_mean": float(numpy.mean(loose)) if loose else None,
        "wall_time_s": wallTime,
        "seconds_per_step_mean": wallTime / max(1, len(records)),
        "runout_trace": trace,
    }
    return summary, profile


def main(argv):
    args = parseArgs(argv)
    if args.rolling_resistance is not None:
        raise SystemExit("lube_runout.py: give rolling resistances with --etas (--rolling-resistance would be "
                         "overridden by them)")
    os.makedirs(args.out, exist_ok=True)
    rules = [(nu, eta) for eta in dict.fromkeys(args.etas) for nu in dict.fromkeys(args.dilations)]
    if args.replot:
        with open(os.path.join(args.out, "runs.pickle"), "rb") as f:
            saved = pickle.load(f)
        report(args, saved["results"], rules, saved["studySeconds"], saved["engineSettings"])
        return
    if args.merge:
        results, seconds, settings, rules = None, 0.0, None, []
        for d in args.merge:
            with open(os.path.join(d, "runs.pickle"), "rb") as f:
                saved = pickle.load(f)
            seconds += saved["studySeconds"]
            settings = settings or saved["engineSettings"]
            if results is None:
                results = saved["results"]
            else:
                for e, more in zip(results, saved["results"]):
                    if abs(e["aspect"] - more["aspect"]) > 1e-12 or e["particles"] != more["particles"]:
                        raise SystemExit("--merge: %s holds other columns (a = %.4f, not %.4f)" % (d, more["aspect"],
                                                                                                  e["aspect"]))
                    e["runs"].update(more["runs"])
                    e["profiles"].update(more["profiles"])
            for run in saved["results"][0]["runs"].values():
                rule = (run["dilation"], run.get("eta", 0.0))
                if rule not in rules:
                    rules.append(rule)
        settings = dict(settings, rollingResistance=sorted({eta for _, eta in rules}))
        with open(os.path.join(args.out, "runs.pickle"), "wb") as f:
            pickle.dump({"results": results, "studySeconds": seconds, "engineSettings": settings}, f)
        report(args, results, rules, seconds, settings)
        return
    O = yade.wrapper.Omega()
    results = []
    study0 = time.time()
    for aNominal in args.aspects:
        n = particlesFor(aNominal, args)
        column = collapse.buildColumn(O, particles=n, aspect=aNominal, mu=args.mu, seed=args.seed)
        h0 = column.height(O)
        L0 = column.width
        a = h0 / L0
        O.saveTmp(TMP)
        tbarTarget = args.tbar_base + args.tbar_per_aspect * aNominal
        steps = args.steps if args.steps else int(round(tbarTarget / args.dtbar))
        fitSmall, fitLarge = lubeRunout(a)
        entry = {"aspect_nominal": aNominal, "aspect": a, "particles": len(column.discs), "L0_m": L0, "h0_m": h0,
                 "L0_over_mean_diameter": L0 / (2 * column.rMean), "h0_over_mean_diameter": h0 / (2 * column.rMean),
                 "initial_porosity": collapse.columnPorosity(O, column), "tbar_target": tbarTarget, "steps": steps,
                 "lube_runout_small_a_fit": fitSmall, "lube_runout_large_a_fit": fitLarge,
                 "lube_runout_regime": "a < 1.8" if a < 1.8 else ("a > 2.8" if a > 2.8 else "transition"),
                 "lube_final_height": lubeHeight(a), "runs": {}, "profiles": {}}
        for j, rule in enumerate(rules):
            label = ("lube_%s_a%g" % (ruleKey(rule).replace("=", "").replace(",", "_"), aNominal)).replace(".", "p").replace("-", "m")
            print("a = %.3f (%d discs, L0 = %.1f d), %s: t-bar %.2f in %d steps" % (a, len(column.discs),
                  entry["L0_over_mean_diameter"], ruleName(rule), tbarTarget, steps), flush=True)
            s, profile = runOne(O, column, rule, h0, tbarTarget, steps, args, label)
            st = s["settle"] or {}
            print("  -> %s: runout %.3f (Lube %.2f / %.2f), H/L0 %.3f (Lube %.2f), t-bar %.2f, %s, run-out change "
                  "%s, max speed %.3g sqrt(g h0), it %s/%s, %s, %.1f s"
                  % ("ok" if s["completed"] else "FAILED at step %d" % s["failure"]["step"], s["runout"], fitSmall,
                     fitLarge, s["final_height"], entry["lube_final_height"], s["tbar_reached"],
                     "at rest" if st.get("settled") else "NOT at rest",
                     "%.2f %%" % (100 * st["runout_change_last_10pct"]) if st else "-",
                     s["max_speed_over_sqrt_gh0_final"],
                     "%.1f" % s["ipm_iterations_mean"] if s["ipm_iterations_mean"] else "-", s["ipm_iterations_max"],
                     s["status_counts"], s["wall_time_s"]), flush=True)
            entry["runs"][ruleKey(rule)] = s
            entry["profiles"][ruleKey(rule)] = profile
        results.append(entry)
    studySeconds = time.time() - study0
    settings = dict(gcd.SETTINGS, **study.solverSettings(args))
    settings["rollingResistance"] = list(dict.fromkeys(args.etas))
    with open(os.path.join(args.out, "runs.pickle"), "wb") as f:
        pickle.dump({"results": results, "studySeconds": studySeconds, "engineSettings": settings}, f)
    report(args, results, rules, studySeconds, settings)


def lateSpread(run):
    """(median, min, max) of the run-out over the last 10 % of the run's time (the front of the connected
    deposit jumps as toe grains join or leave it)."""
    trace = run.get("runout_trace") or []
    if len(trace) < 2:
        return run["runout"], run["runout"], run["runout"]
    tEnd = trace[-1][0]
    late = [r for t, r in trace if t >= 0.9 * tEnd - 1e-12]
    return float(numpy.median(late)), float(min(late)), float(max(late))


def report(args, results, rules, studySeconds, settings):
    for e in results:
        for run in e["runs"].values():
            m, lo, hi = lateSpread(run)
            run["runout_median_last_10pct"], run["runout_min_last_10pct"], run["runout_max_last_10pct"] = m, lo, hi
    pre = os.path.join(args.out, args.prefix)
    # Run-out and height against a.
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10.5, 4.4))
    aa = numpy.logspace(math.log10(0.3), math.log10(6.0), 200)
    small, large = aa <= 1.8, aa >= 2.8
    ax1.loglog(aa[small], 1.2 * aa[small], "k-", lw=1.2, label="Lube et al. 2005: 1.2 a (a < 1.8)")
    ax1.loglog(aa[large], 1.9 * aa[large] ** (2 / 3.0), "k--", lw=1.2, label="Lube et al. 2005: 1.9 a^(2/3) (a > 2.8)")
    ax1.loglog(aa[~small], 1.2 * aa[~small], "k-", lw=0.5, alpha=0.4)
    ax1.loglog(aa[~large], 1.9 * aa[~large] ** (2 / 3.0), "k--", lw=0.5, alpha=0.4)
    hs, hl = aa <= 1.15, aa >= 1.15
    ax2.loglog(aa[hs], aa[hs], "k-", lw=1.2, label="Lube et al. 2005: a (a < 1.15)")
    ax2.loglog(aa[hl], aa[hl] ** 0.4, "k--", lw=1.2, label="Lube et al. 2005: a^(2/5) (a > 1.15)")
    failedRuns = []
    for j, rule in enumerate(rules):
        key = ruleKey(rule)
        done = [e for e in results if e["runs"][key]["completed"]]
        failedRuns += ["%s at a = %.2f" % (ruleName(rule), e["aspect"]) for e in results if not e["runs"][key]["completed"]]
        if not done:
            continue
        kw = dict(color=RULE_COLOURS[j % 5], marker=RULE_MARKERS[j % 5], ms=7, ls="none", mfc="none" if j else None)
        notRest = [e for e in done if not (e["runs"][key]["settle"] or {}).get("settled")]
        ax1.loglog([e["aspect"] for e in done], [e["runs"][key]["runout"] for e in done], label=ruleName(rule), **kw)
        ax1.errorbar([e["aspect"] for e in done], [e["runs"][key]["runout"] for e in done],
                     yerr=[[e["runs"][key]["runout"] - e["runs"][key]["runout_min_last_10pct"] for e in done],
                           [e["runs"][key]["runout_max_last_10pct"] - e["runs"][key]["runout"] for e in done]],
                     fmt="none", ecolor=RULE_COLOURS[j % 5], elinewidth=0.8, capsize=2)
        ax2.loglog([e["aspect"] for e in done], [e["runs"][key]["final_height"] for e in done], label=ruleName(rule),
                   **kw)
        if notRest:
            ax1.loglog([e["aspect"] for e in notRest], [e["runs"][key]["runout"] for e in notRest], "k+", ms=12,
                       label="%s: not at rest at the end" % ruleName(rule))
    if failedRuns:
        ax1.text(0.98, 0.02, "failed runs (not shown):\n" + "\n".join(failedRuns), transform=ax1.transAxes,
                 fontsize=6, va="bottom", ha="right", color="firebrick")
    ax1.set_xlabel("a = h0 / L0")
    ax1.set_ylabel("run-out (L_inf - L0) / L0")
    ax1.set_title("bars: run-out range over the last 10 % of t", fontsize=8)
    ax1.grid(True, which="both", alpha=0.3)
    ax1.legend(fontsize=7, loc="upper left")
    ax2.set_xlabel("a = h0 / L0")
    ax2.set_ylabel("final height H_inf / L0")
    ax2.grid(True, which="both", alpha=0.3)
    ax2.legend(fontsize=7)
    fig.suptitle("2D column collapse, mu = %g, gcd vs Lube et al. (2005)" % args.mu, fontsize=10)
    fig.tight_layout()
    fig.savefig(pre + "runout_height.png", dpi=120)
    plt.close(fig)
    # Profiles.
    fig, axes = plt.subplots(len(results), 1, squeeze=False, figsize=(8.0, 1.9 * len(results) + 0.5))
    for i, e in enumerate(results):
        ax = axes[i][0]
        for j, rule in enumerate(rules):
            prof = e["profiles"][ruleKey(rule)]
            if prof:
                ax.plot([p[0] / e["L0_m"] for p in prof], [p[1] / e["L0_m"] for p in prof],
                        color=RULE_COLOURS[j % 5], lw=1.1, label=ruleName(rule))
        ax.axvline(1.0, color="grey", lw=0.6, ls=":")
        ax.set_ylabel("h / L0")
        ax.set_title("a = %.2f: t-bar %s" % (e["aspect"], ", ".join("%.1f" % e["runs"][ruleKey(rule)]["tbar_reached"]
                                                                    for rule in rules)), fontsize=8)
        ax.grid(True, alpha=0.3)
        if i == 0:
            ax.legend(fontsize=7)
    axes[-1][0].set_xlabel("x / L0")
    fig.tight_layout()
    fig.savefig(pre + "profiles.png", dpi=120)
    plt.close(fig)

    results = [{k: v for k, v in e.items() if k != "profiles"} for e in results]
    summary = {"mu": args.mu, "theta": args.theta, "seed": args.seed, "dtbar": args.dtbar, "steps": args.steps,
               "tbar_rule": "%g + %g a" % (args.tbar_base, args.tbar_per_aspect),
               "settle_criteria": {"runout_change_last_10pct_below": args.settle_runout,
                                   "deposit_max_speed_over_sqrt_gh0_below": args.settle_speed},
               "engine_settings": settings,
               "study_wall_time_s": studySeconds, "aspects": results,
               "cases": [{"aspect_ratio": e["aspect"], "eta": e["runs"][ruleKey(rule)]["eta"],
                          "dilation": e["runs"][ruleKey(rule)]["dilation"],
                          "runout": e["runs"][ruleKey(rule)]["runout"],
                          "final_height": e["runs"][ruleKey(rule)]["final_height"],
                          "completed": e["runs"][ruleKey(rule)]["completed"],
                          "at_rest": bool((e["runs"][ruleKey(rule)]["settle"] or {}).get("settled")),
                          "lube_runout": lubeFit(e["aspect"]), "lube_final_height": e["lube_final_height"]}
                         for e in results for rule in rules]}
    with open(os.path.join(args.out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
    print("study: %.1f s; %s" % (studySeconds, args.out), flush=True)
    print("%6s %5s  %-18s %8s %15s %8s %8s %7s %7s %6s %9s %8s %8s %s" % ("a", "discs", "rule", "runout",
          "late min-max", "Lube<1.8", "Lube>2.8", "H/L0", "LubeH", "t-bar", "dRunout%", "vmax", "vmean", "status"))
    for e in results:
        for rule in rules:
            s = e["runs"][ruleKey(rule)]
            st = s["settle"] or {}
            print("%6.3f %5d  %-18s %8.3f %7.3f-%-7.3f %8.3f %8.3f %7.3f %7.3f %6.2f %9s %8.3g %8.2g %s"
                  % (e["aspect"], e["particles"], s["rule"], s["runout"], s["runout_min_last_10pct"],
                     s["runout_max_last_10pct"], e["lube_runout_small_a_fit"],
                     e["lube_runout_large_a_fit"], s["final_height"], e["lube_final_height"], s["tbar_reached"],
                     "%.2f" % (100 * st["runout_change_last_10pct"]) if st else "-",
                     s["max_speed_over_sqrt_gh0_final"], st.get("mean_speed_over_sqrt_gh0", float("nan")),
                     "ok" if s["completed"] else "FAILED@%d" % s["failure"]["step"]), flush=True)


main(sys.argv[1:])
