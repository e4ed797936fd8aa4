#!/usr/bin/env python3
"""Decide a preregistered claim from sweep folders: medians and interquartile
means with stratified-bootstrap intervals (Agarwal et al., NeurIPS 2021).

Reads only each run's summary.json, as `grail sweep` writes them:
<sweep>/<selector>/seed-<n>/summary.json. Every SWEEP given is one stratum
(a scenario, or a layout); a selector is named as it is in the sweep folder,
or as SEL+VARIANT for the runs of SEL in the folder <sweep>-VARIANT (the same
scenario and seeds under other settings, e.g. `c-grail+noplan` reads
<sweep>-noplan/c-grail/).

  claims.py table --milestone M [--unit U] SWEEP... [--selectors A,B,...]
      per selector: runs, runs that got there, median and IQM with their
      95 % intervals.
  claims.py ratio --milestone M [--unit U] --a SEL --b SEL SWEEP... [--layouts]
      A / B for the median and for the IQM, with 95 % intervals.

Milestones: overall_100, overall_095, all_learned, learned:a (goal a
learned), learned:a,b,c,d (the last of those goals learned), wasted (the
share of wasted trials). A run that never got there counts at its length
(epochs or trials, by --unit: epoch, the default, or trial).

The bootstrap: 10 000 times, in every stratum the seeds are drawn again with
replacement, the same seeds for A and B (the runs of one seed share their
start), and the statistic is computed over all strata pooled; the interval is
the 2.5 % and 97.5 % quantiles. With --layouts the strata are drawn again
too, before the seeds within each (a two-stage bootstrap: the interval then
holds for layouts like these, not only for these layouts). The random stream
is fixed, so the same folders always give the same numbers. Only the seeds
present for every selector in a stratum are used.

Pure Python and numpy; `--csv FILE` also writes the rows as CSV.
"""
import argparse, csv, json, os, sys

import numpy as np

REPS = 10_000


def iqm(x):
    """Interquartile mean: the mean of the middle half, int(n/4) cut from
    each end (scipy.stats.trim_mean(x, 0.25))."""
    x = np.sort(np.asarray(x, dtype=float), axis=-1)
    n = x.shape[-1]
    cut = n // 4
    return x[..., cut : n - cut].mean(axis=-1)


def median(x):
    return np.median(np.asarray(x, dtype=float), axis=-1)


STATS = {"median": median, "iqm": iqm}


def folder(sweep, spec):
    sel, _, variant = spec.partition("+")
    root = f"{sweep.rstrip('/')}-{variant}" if variant else sweep
    return os.path.join(root, sel)


def value(summary, milestone, unit):
    """The milestone's value in one run: (value, got there)."""
    length = summary["epochs"] if unit == "epoch" else summary["trials"]
    if milestone == "wasted":
        return summary["wasted_fraction"], True
    m = summary["milestones"]
    if milestone.startswith("learned:"):
        goals = milestone.split(":", 1)[1].split(",")
        for g in goals:
            if g not in summary["goals"]:
                sys.exit(f"claims.py: milestone {milestone}: no goal `{g}` in {summary['scenario']}")
        hits = [m["goal_learned"].get(g) for g in goals]
        if any(h is None for h in hits):
            return float(length), False
        return float(max(h[unit] for h in hits)), True
    if milestone not in m:
        sys.exit(f"claims.py: unknown milestone `{milestone}` (see --help)")
    hit = m[milestone]
    return (float(length), False) if hit is None else (float(hit[unit]), True)


def load(sweep, spec, milestone, unit):
    """{seed: (value, got there)} of one selector in one stratum."""
    d = folder(sweep, spec)
    if not os.path.isdir(d):
        sys.exit(f"claims.py: no runs of `{spec}` in {sweep}: {d} is not a folder")
    out = {}
    for name in os.listdir(d):
        path = os.path.join(d, name, "summary.json")
        if name.startswith("seed-") and os.path.isfile(path):
            with open(path) as f:
                out[int(name[5:])] = value(json.load(f), milestone, unit)
    return out


def strata(sweeps, specs, milestone, unit):
    """Per stratum, an array [selector][seed] of values over the seeds
    every selector has, and the count that got there."""
    out = []
    for sweep in sweeps:
        runs = [load(sweep, s, milestone, unit) for s in specs]
        seeds = sorted(set.intersection(*(set(r) for r in runs)))
        if not seeds:
            sys.exit(f"claims.py: {sweep}: no seed has a run of every one of {specs}")
        vals = np.array([[r[k][0] for k in seeds] for r in runs])
        got = np.array([[r[k][1] for k in seeds] for r in runs])
        out.append((sweep, seeds, vals, got))
    return out


def draws(data, layouts, rng):
    """REPS bootstrap draws: an index array of (stratum, seed) per draw."""
    sizes = [len(seeds) for _, seeds, _, _ in data]
    picks = []
    for _ in range(REPS):
        chosen = rng.integers(0, len(data), len(data)) if layouts else range(len(data))
        picks.append([(s, rng.integers(0, sizes[s], sizes[s])) for s in chosen])
    return picks


def pooled(data, pick, row):
    return np.concatenate([data[s][2][row][idx] for s, idx in pick])


def interval(samples):
    lo, hi = np.quantile(samples, [0.025, 0.975])
    return float(lo), float(hi)


def fmt(x):
    return f"{x:.3g}" if abs(x) < 10 else f"{x:.0f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("what", choices=["table", "ratio"])
    ap.add_argument("sweeps", nargs="+", metavar="SWEEP")
    ap.add_argument("--milestone", required=True)
    ap.add_argument("--unit", choices=["epoch", "trial"], default="epoch")
    ap.add_argument("--selectors", default="random,grail,c-grail,m-grail")
    ap.add_argument("--a")
    ap.add_argument("--b")
    ap.add_argument("--layouts", action="store_true")
    ap.add_argument("--csv")
    args = ap.parse_args()
    rng = np.random.default_rng(20211206)
    rows = []
    if args.what == "table":
        specs = args.selectors.split(",")
        data = strata(args.sweeps, specs, args.milestone, args.unit)
        picks = draws(data, args.layouts, rng)
        print(f"| selector ({args.milestone}, {args.unit}s) | runs | got there | median [95 %] | IQM [95 %] |")
        print("|---|---|---|---|---|")
        for i, spec in enumerate(specs):
            allv = np.concatenate([d[2][i] for d in data])
            got = int(sum(d[3][i].sum() for d in data))
            row = {"selector": spec, "runs": len(allv), "got_there": got}
            cells = []
            for name, f in STATS.items():
                point = float(f(allv))
                lo, hi = interval([f(pooled(data, p, i)) for p in picks])
                row.update({name: point, f"{name}_lo": lo, f"{name}_hi": hi})
                cells.append(f"{fmt(point)} [{fmt(lo)}–{fmt(hi)}]")
            print(f"| {spec} | {len(allv)} | {got} | {cells[0]} | {cells[1]} |")
            rows.append(row)
    else:
        if not (args.a and args.b):
            sys.exit("claims.py: ratio needs --a and --b")
        data = strata(args.sweeps, [args.a, args.b], args.milestone, args.unit)
        picks = draws(data, args.layouts, rng)
        a = np.concatenate([d[2][0] for d in data])
        b = np.concatenate([d[2][1] for d in data])
        sooner = int(sum((d[2][0] < d[2][1]).sum() for d in data))
        later = int(sum((d[2][0] > d[2][1]).sum() for d in data))
        row = {"a": args.a, "b": args.b, "milestone": args.milestone, "pairs": len(a),
               "a_sooner": sooner, "a_later": later}
        cells = []
        for name, f in STATS.items():
            point = float(f(a) / f(b))
            lo, hi = interval([f(pooled(data, p, 0)) / f(pooled(data, p, 1)) for p in picks])
            row.update({name: point, f"{name}_lo": lo, f"{name}_hi": hi})
            cells.append(f"{point:.2f} [{lo:.2f}–{hi:.2f}]")
        strat = f"{len(data)} strata" + (", layouts drawn" if args.layouts else "")
        print(f"| {args.a} / {args.b} | {args.milestone} | {len(a)} pairs, {strat} | median {cells[0]} | IQM {cells[1]} | sooner/later {sooner}/{later} |")
        rows.append(row)
    if args.csv:
        with open(args.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)


if __name__ == "__main__":
    main()
