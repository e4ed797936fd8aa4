#!/usr/bin/env python3
"""Tune the plain algorithm (`--preset paper`) on the tuning seeds, fairly to
every selector (docs/preregistered/plain.md).

  tune_plain.py GRAIL OUT [SEEDS]

A coordinate search over the plain algorithm's free values, in this order:
selector.tau, selector.alpha, competence.beta, expert.critic_rate,
expert.actor_rate, each over the candidates below. For each candidate the
settings so far plus that value are swept on experiment 1 (GRAIL, C-GRAIL)
and experiment 2 (C-GRAIL, M-GRAIL) over SEEDS (default 1..10); its score is
the mean of four medians, each over the seeds and each divided by the run's
length: experiment 1's trials to every goal learned for GRAIL and for
C-GRAIL, experiment 2's epochs to overall 1.0 for C-GRAIL and for M-GRAIL (a
run that never got there counts at its length). The lowest score keeps its
value; a tie keeps the value already in force. No selector's lead enters
the score: a setting that speeds one selector and slows another by as much
scores the same.

Writes OUT/<key>=<value>/<scenario>/ sweep folders, prints each candidate's
medians and score, and ends with the chosen settings as `--set` flags
(also written to OUT/chosen.txt).
"""
import json, os, statistics, subprocess, sys

from claims import value

SEARCH = [
    ("selector.tau", ["0.01", "0.003", "0.03", "0.1"]),
    ("selector.alpha", ["0.1", "0.03", "0.3"]),
    ("competence.beta", ["0.1", "0.03", "0.3"]),
    ("expert.critic_rate", ["0.2", "0.1", "0.4"]),
    ("expert.actor_rate", ["0.2", "0.1", "0.4"]),
]
CELLS = [
    ("contextual", "grail", "all_learned", "trial"),
    ("contextual", "c-grail", "all_learned", "trial"),
    ("interdependent", "c-grail", "overall_100", "epoch"),
    ("interdependent", "m-grail", "overall_100", "epoch"),
]


def sweep(grail, out, scenario, selectors, seeds, sets):
    cmd = [grail, "sweep", "--scenario", scenario, "--preset", "paper",
           "--selectors", ",".join(selectors), "--seeds", seeds, "--jobs", "2", "--out", out]
    for s in sets:
        cmd += ["--set", s]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)


def normalised(folder, milestone, unit):
    """The median over a selector's runs of `milestone` over the run's
    length (claims.value: a run that never got there counts at its length)."""
    vals = []
    for name in sorted(os.listdir(folder)):
        with open(os.path.join(folder, name, "summary.json")) as f:
            s = json.load(f)
        length = s["epochs"] if unit == "epoch" else s["trials"]
        vals.append(value(s, milestone, unit)[0] / length)
    return statistics.median(vals)


def score(grail, out, seeds, sets):
    by_scenario = {}
    for scenario, sel, _, _ in CELLS:
        by_scenario.setdefault(scenario, []).append(sel)
    for scenario, sels in by_scenario.items():
        sweep(grail, os.path.join(out, scenario), scenario, sels, seeds, sets)
    meds = [normalised(os.path.join(out, sc, sel), m, u) for sc, sel, m, u in CELLS]
    return sum(meds) / len(meds), meds


def main():
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__)
    grail, out = sys.argv[1], sys.argv[2]
    seeds = sys.argv[3] if len(sys.argv) == 4 else "1..10"
    chosen = {}
    memo = {}
    print("| setting | exp 1 GRAIL | exp 1 C-GRAIL | exp 2 C-GRAIL | exp 2 M-GRAIL | score |")
    print("|---|---|---|---|---|---|")
    for key, candidates in SEARCH:
        best = None
        for value in candidates:
            trial = dict(chosen, **{key: value})
            sets = [f"{k}={v}" for k, v in trial.items()]
            label = " ".join(sets)
            if label not in memo:
                folder = os.path.join(out, label.replace(" ", "_"))
                memo[label] = score(grail, folder, seeds, sets)
                s, meds = memo[label]
                print(f"| {label} | " + " | ".join(f"{m:.3f}" for m in meds) + f" | {s:.4f} |", flush=True)
            s = memo[label][0]
            if best is None or s < best[0]:
                best = (s, value)
        chosen[key] = best[1]
    flags = " ".join(f"--set {k}={v}" for k, v in chosen.items())
    print(f"chosen: {flags}")
    with open(os.path.join(out, "chosen.txt"), "w") as f:
        f.write(flags + "\n")


if __name__ == "__main__":
    main()
