"""The table of bench/search/run.sh: per problem and method, the median over
seeds (and the range) of the hypervolume at the problem's fixed reference,
the fewest messages at convergence no slower than the starting design's,
the front's fewest messages and fastest convergence inside the box, and the
evaluations, wall time and evaluations per second."""
import json
import os
import statistics
import sys

out, seeds, methods, problems = sys.argv[1], sys.argv[2].split(), sys.argv[3].split(), sys.argv[4].split()


def hv2(points, ref):
    pts = sorted(p for p in points if p[0] < ref[0] and p[1] < ref[1])
    nd, best = [], ref[1]
    for x, y in pts:
        if y < best:
            nd.append((x, y))
            best = y
    area = sum(((nd[k + 1][0] if k + 1 < len(nd) else ref[0]) - x) * (ref[1] - y)
               for k, (x, y) in enumerate(nd))
    return area, nd


def med(values):
    values = [v for v in values if v is not None]
    return statistics.median(values) if values else None


def fmt(v, f="%.0f"):
    return "–" if v is None else f % v


print("| problem | method | HV at ref (median, min–max) | fewest msgs at ≤ start's conv. | fewest msgs in box | fastest conv. in box [s] | evaluations | wall [s] | eval/s |")
print("|---|---|---|---|---|---|---|---|---|")
def problem_dir(p):
    return p if os.path.isdir(p) else f"examples/{p}"


for problem in problems:
    pdir = problem_dir(problem)
    ref = json.load(open(f"{pdir}/pareto.json"))["pareto"]["reference"]
    problem = os.path.basename(pdir)
    for method in methods:
        rows = []
        for seed in seeds:
            try:
                front = json.load(open(f"{out}/{problem}-{method}-{seed}/front.json"))
            except (OSError, ValueError):
                continue
            names = front["objectives"]
            pts = [(p["objectives"][names[0]], p["objectives"][names[1]]) for p in front["points"]]
            area, nd = hv2(pts, ref)
            base_conv = front["baseline"]["objectives"][1]
            at_base = [x for x, y in pts if y <= base_conv]
            rows.append(dict(hv=area, at_base=min(at_base) if at_base else None,
                             fewest=nd[0][0] if nd else None, fastest=nd[-1][1] if nd else None,
                             evals=front["evaluations"], wall=front.get("wall_time")))
        if not rows:
            continue
        hvs = [r["hv"] for r in rows]
        wall = med([r["wall"] for r in rows])
        evals = med([r["evals"] for r in rows])
        print(f"| {problem} | {method} | {med(hvs):.0f} ({min(hvs):.0f}–{max(hvs):.0f}) | "
              f"{fmt(med([r['at_base'] for r in rows]))} | {fmt(med([r['fewest'] for r in rows]))} | "
              f"{fmt(med([r['fastest'] for r in rows]), '%.2f')} | {evals:.0f} | {fmt(wall, '%.1f')} | "
              f"{fmt(evals / wall if wall else None)} |")
print(f"\nseeds {' '.join(seeds)}; medians over the seeds; reference points: "
      + ", ".join(f"{os.path.basename(problem_dir(p))} "
                  f"{json.load(open(problem_dir(p) + '/pareto.json'))['pareto']['reference']}"
                  for p in problems))
