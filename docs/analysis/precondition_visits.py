#!/usr/bin/env python3
"""Counts from a sweep's records that `grail report` does not print.

Reads only each run's trials.csv (goal, state, success) and summary.json
(milestones.goal_learned), as `grail sweep` writes them:
<sweep>/<selector>/seed-<n>/.

  precondition_visits.py tries SWEEP GOAL PRE...
      per selector, the median per run of the trials of GOAL that began
      with every sphere in PRE lit (the whole run).
  precondition_visits.py until SWEEP GOAL PRE...
      per selector, from the run's start to GOAL's learned milestone (or
      the run's end): trials of GOAL with PRE lit, its successes, epochs in
      which PRE was lit (medians); then, from GOAL's first success with PRE
      lit to the milestone: trials, tries of GOAL with PRE lit (medians),
      trials per try (median), the share of the trials beginning with PRE
      lit that chose GOAL (pooled) and such trials per 100 (mean over runs
      over mean span).
"""
import csv, json, os, statistics as st, sys

NAMES = "abcdef"


def runs(sweep, selector):
    d = os.path.join(sweep, selector)
    for seed in sorted(os.listdir(d)):
        run = os.path.join(d, seed)
        summary = json.load(open(os.path.join(run, "summary.json")))
        yield summary, list(csv.DictReader(open(os.path.join(run, "trials.csv"))))


def lit(row, pres):
    spheres = row["state"].split("|")[-1]
    return all(spheres[NAMES.index(p)] == "1" for p in pres)


def tries(sweep, goal, pres):
    for sel in sorted(os.listdir(sweep)):
        n = [sum(r["goal"] == goal and lit(r, pres) for r in rows) for _, rows in runs(sweep, sel)]
        print(f"{sel}: {goal} tried with {'+'.join(pres)} lit, median per run {st.median(n)}")


def until(sweep, goal, pres):
    for sel in sorted(os.listdir(sweep)):
        a, b = [], []
        chosen = begun = 0
        for summary, rows in runs(sweep, sel):
            m = summary["milestones"]["goal_learned"].get(goal)
            end = m["trial"] if m else summary["trials"]
            rows = [r for r in rows if int(r["trial"]) <= end]
            mine = [r for r in rows if r["goal"] == goal and lit(r, pres)]
            epochs = {r["epoch"] for r in rows if lit(r, pres)}
            a.append((len(mine), sum(r["success"] == "1" for r in mine), len(epochs)))
            first = next((int(r["trial"]) for r in mine if r["success"] == "1"), end)
            after = [r for r in rows if int(r["trial"]) > first]
            n = sum(r["goal"] == goal and lit(r, pres) for r in after)
            begun_here = [r for r in after if lit(r, pres)]
            chosen += sum(r["goal"] == goal for r in begun_here)
            begun += len(begun_here)
            b.append((end - first, n, (end - first) / max(n, 1), len(begun_here)))
        med = lambda xs, i: st.median(x[i] for x in xs)
        span = st.mean(x[0] for x in b)
        print(
            f"{sel}: until learned: tries {med(a, 0)}, successes {med(a, 1)}, epochs lit {med(a, 2)}; "
            f"first success to learned: trials {med(b, 0)}, tries {med(b, 1)}, trials per try {med(b, 2):.0f}, "
            f"chose {goal} in {100 * chosen / max(begun, 1):.0f}% of the trials begun lit, "
            f"{100 * st.mean(x[3] for x in b) / max(span, 1):.1f} such trials per 100"
        )


if __name__ == "__main__":
    mode, sweep, goal, *pres = sys.argv[1:]
    {"tries": tries, "until": until}[mode](sweep, goal, pres)
