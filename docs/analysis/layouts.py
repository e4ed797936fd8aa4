#!/usr/bin/env python3
"""Draw a study's sphere layouts from `grail calibrate --choose 6 --layouts FILE`
and write experiment 2 on each of them.

  layouts.py CSV COUNT MAX_SHARED TEMPLATE OUT_DIR

Walks the layouts of CSV best first (the rule of `grail calibrate --choose`:
docs/design.md, "The world") and takes a layout when it shares at most
MAX_SHARED of its centres with every layout already taken, until COUNT are
taken (fewer if the list runs out: said on stderr). For each, writes
OUT_DIR/layout-NN.toml: TEMPLATE (a scenario file) with its six spheres'
positions replaced by the layout's centres, member k (in the CSV's order)
becoming the k-th sphere of TEMPLATE, so the chain and every other rule stay
as they are. Prints one line per layout taken: its rank and members.
"""
import csv, os, re, sys


def main():
    if len(sys.argv) != 6:
        sys.exit(__doc__)
    path, count, shared, template, out = sys.argv[1:]
    count, shared = int(count), int(shared)
    layouts = {}
    with open(path) as f:
        for row in csv.DictReader(f):
            layouts.setdefault(int(row["rank"]), []).append(row)
    text = open(template).read()
    positions = re.findall(r"^position = \[[^\]]*\]$", text, re.M)
    if len(positions) != 6:
        sys.exit(f"layouts.py: {template}: expected six `position = [...]` lines, found {len(positions)}")
    taken = []
    for rank in sorted(layouts):
        members = layouts[rank]
        names = {m["name"] for m in members}
        if all(len(names & t) <= shared for _, t in taken):
            taken.append((rank, names))
            n = len(taken)
            spheres = iter(members)
            body = re.sub(
                r"^position = \[[^\]]*\]$",
                lambda _: "position = [{x}, {y}, {z}]".format(**next(spheres)),
                text,
                flags=re.M,
            )
            head = (
                f"# Layout {n:02} of the layout study (docs/preregistered/layouts.md): rank {rank} of\n"
                f"# `grail calibrate --choose 6`, members {', '.join(m['name'] for m in members)}\n"
                f"# as {', '.join('abcdef')}; everything else is {os.path.basename(template)}.\n"
            )
            body = re.sub(r'^name = "([^"]*)"$', f'name = "\\1-layout-{n:02}"', body, count=1, flags=re.M)
            os.makedirs(out, exist_ok=True)
            with open(os.path.join(out, f"layout-{n:02}.toml"), "w") as f:
                f.write(head + body)
            print(f"layout-{n:02}: rank {rank}: {', '.join(m['name'] for m in members)}")
            if n == count:
                return
    print(f"layouts.py: only {len(taken)} layouts share at most {shared} centres", file=sys.stderr)


if __name__ == "__main__":
    main()
