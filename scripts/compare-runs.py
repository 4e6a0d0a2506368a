#!/usr/bin/env python3
"""Runs the same petune commands with two executables and compares every
output byte for byte, except what measures the machine (wall times,
evaluation rates, the lock file's process id, the output directory's own
name): a refactoring must leave every result unchanged.

    scripts/compare-runs.py OLD_PETUNE NEW_PETUNE [--work DIR] [--quick]

Runs `simulate --out` and `check` of the paper and heterogeneous examples,
`tune` of the paper example (examples/paper/tune.json), `pareto` of both
examples (their pareto.json; --quick: the paper's tune only, no pareto),
`export` of the paper front's knee (JSON, C header, C controller) and
`robustness` of the paper example. Exit status 0 when every output is equal,
1 otherwise (the differing files are listed).
"""
import argparse
import csv
import io
import json
import os
import re
import shutil
import sqlite3
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# Keys and columns that hold machine measurements.
TIMING_KEYS = {"wall_time", "elapsed", "per_second", "eta", "evaluations_per_second",
               "wall_time_s"}


def commands(quick):
    ex = os.path.join(ROOT, "examples")
    paper, het = f"{ex}/paper/problem.json", f"{ex}/heterogeneous/problem.json"
    runs = [
        ("check_paper", ["check", paper, "--json"]),
        ("check_het", ["check", het, "--json"]),
        ("sim_paper", ["simulate", paper, "--out", "{out}"]),
        ("sim_het", ["simulate", het, "--out", "{out}"]),
        ("tune_paper", ["tune", paper, "--spec", f"{ex}/paper/tune.json", "--out", "{out}"]),
        ("robust_paper", ["robustness", paper, "--scenarios", f"{ex}/paper/robust.json",
                          "--out", "{out}"]),
    ]
    if not quick:
        runs += [
            ("pareto_paper", ["pareto", paper, "--spec", f"{ex}/paper/pareto.json",
                              "--out", "{out}"]),
            ("pareto_het", ["pareto", het, "--spec", f"{ex}/heterogeneous/pareto.json",
                            "--out", "{out}"]),
            ("export_knee_json", ["export", "{dir:pareto_paper}", "--pick", "knee", "-o",
                                  "{out}.json"]),
            ("export_knee_h", ["export", "{dir:pareto_paper}", "--pick", "knee", "--format",
                               "c-header", "-o", "{out}.h"]),
            ("export_knee_c", ["export", "{dir:pareto_paper}", "--pick", "knee", "--format",
                               "c", "-o", "{out}"]),
        ]
    return runs


def normalise_text(text, root):
    text = text.replace(root, "<run>")
    lines = []
    for line in text.splitlines():
        # Progress lines come at a rate the machine sets: compare the rest.
        if re.search(r"eval/s|ETA \d|scenarios/s", line):
            continue
        # Durations of the run itself ("15961 evaluations ..., 53.29 s",
        # "wall time 3.61 s", "about 27.2 s of computing saved"); the
        # results are in the JSON files, compared in full.
        if re.search(r"evaluations|wall time|computing saved", line):
            line = re.sub(r"\b\d+(\.\d+)? s\b", "<t> s", line)
        lines.append(line)
    return "\n".join(lines)


def timing_key(key):
    return key in TIMING_KEYS or "wall_time" in key


# The run directories' own names (set by main): output that names its
# directory (a provenance's "source") is compared without them.
RUN_ROOTS = []


def normalise_json(value):
    if isinstance(value, str):
        for root in RUN_ROOTS:
            value = value.replace(root, "<run>")
        return value
    if isinstance(value, dict):
        return {k: normalise_json(v) for k, v in value.items() if not timing_key(k)}
    if isinstance(value, list):
        return [normalise_json(v) for v in value]
    return value


def normalise_csv(text):
    rows = list(csv.reader(io.StringIO(text)))
    if not rows:
        return rows
    keep = [k for k, name in enumerate(rows[0]) if not timing_key(name)]
    return [[r[k] for k in keep if k < len(r)] for r in rows]


def normalise_sqlite(path):
    con = sqlite3.connect(path)
    out = {}
    for (table,) in con.execute("SELECT name FROM sqlite_master WHERE type='table'"):
        cur = con.execute(f"SELECT * FROM {table}")
        names = [d[0] for d in cur.description]
        rows = []
        for r in cur:
            row = {}
            for n, v in zip(names, r):
                if timing_key(n):
                    continue
                if isinstance(v, str) and v[:1] in "{[":
                    try:
                        v = normalise_json(json.loads(v))
                    except ValueError:
                        pass
                row[n] = v
            rows.append(row)
        out[table] = rows
    con.close()
    return out


def read_normalised(path, root):
    name = os.path.basename(path)
    if name == ".petune-lock":
        return None
    if name.endswith((".sqlite", ".db")):
        return normalise_sqlite(path)
    with open(path, "rb") as f:
        data = f.read()
    if name.endswith(".json"):
        return normalise_json(json.loads(data))
    if name.endswith(".csv"):
        return normalise_csv(data.decode())
    try:
        return normalise_text(data.decode(), root)
    except UnicodeDecodeError:
        return data


def run_all(petune, work, quick):
    if os.path.exists(work):
        shutil.rmtree(work)
    os.makedirs(work)
    dirs = {}
    for name, args in commands(quick):
        out = os.path.join(work, name)
        argv = [petune] + [a.format(out=out) if "{dir:" not in a else
                           dirs[a[5:-1]] for a in args]
        p = subprocess.run(argv, capture_output=True, text=True, cwd=ROOT)
        with open(os.path.join(work, name + ".stdout"), "w") as f:
            f.write(p.stdout)
        with open(os.path.join(work, name + ".stderr"), "w") as f:
            f.write(p.stderr + f"\nexit status {p.returncode}\n")
        dirs[name] = out
        print(f"  {name}: exit {p.returncode}", flush=True)


def files_below(work):
    out = []
    for base, _, names in os.walk(work):
        for n in names:
            out.append(os.path.relpath(os.path.join(base, n), work))
    return sorted(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--work", default="/tmp/petune-compare-runs")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--compare-only", action="store_true",
                    help="compare the outputs already in --work (no run)")
    a = ap.parse_args()
    roots = {label: os.path.join(os.path.abspath(a.work), label) for label in ("old", "new")}
    RUN_ROOTS.extend(roots.values())
    if not a.compare_only:
        for label, exe in (("old", a.old), ("new", a.new)):
            print(f"{label}: {exe}", flush=True)
            run_all(os.path.abspath(exe), roots[label], a.quick)
    old_files, new_files = files_below(roots["old"]), files_below(roots["new"])
    differ = sorted(set(old_files) ^ set(new_files))
    for f in sorted(set(old_files) & set(new_files)):
        x = read_normalised(os.path.join(roots["old"], f), roots["old"])
        y = read_normalised(os.path.join(roots["new"], f), roots["new"])
        if x != y:
            differ.append(f)
    print(f"{len(old_files)} files compared; {len(differ)} differ")
    for f in differ:
        print(f"  differs: {f}")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
