"""petune and its peers side by side (bench/search/peer.sh): per problem and
method, the median over seeds (and the range) of the hypervolume at the
problem's fixed reference, the ratio of petune's median hypervolume to the
method's, the fewest messages at convergence no slower than the starting
design's, the front's fewest messages and fastest convergence inside the
box, evaluations, wall time and evaluations per second.

    python3 bench/search/peer_table.py OUT SEEDS METHODS PROBLEMS

A method named optuna-... is read from OUT/<problem>-<method>-<seed>/summary.json
(bench/search/peer_optuna.py), any other from OUT/<problem>-<method>-<seed>/front.json
(a `petune pareto` run of bench/search/run.sh), its hypervolume recomputed at
the spec's reference with the same function as the peer's. "HV at petune's
wall time": for a sequential peer run, the hypervolume of the trials that
had ended when petune's run of the same problem and seed ended (its
summary's hypervolume_by_trials; equal wall time without a second run).
"petune / method" is the ratio of the median hypervolumes."""
import json
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from peer_optuna import front_2d, hypervolume_2d  # noqa: E402


def problem_dir(p):
    return p if os.path.isdir(p) else f"examples/{p}"


def med(values):
    values = [v for v in values if v is not None]
    return statistics.median(values) if values else None


def fmt(v, f="%.0f"):
    return "–" if v is None else f % v


def reference(pdir):
    return json.load(open(f"{pdir}/pareto.json")).get("pareto", {}).get("reference")


def petune_row(path, ref):
    front = json.load(open(f"{path}/front.json"))
    names = front["objectives"]
    ref = ref or front["reference"]
    pts = [(p["objectives"][names[0]], p["objectives"][names[1]]) for p in front["points"]]
    nd = front_2d(pts, ref)
    base_conv = front["baseline"]["objectives"][1]
    at_base = [x for x, y in front_2d(pts) if y <= base_conv]
    area = hypervolume_2d(pts, ref)
    return dict(hv=area, at_base=min(at_base) if at_base else None,
                fewest=nd[0][0] if nd else None, fastest=nd[-1][1] if nd else None,
                evals=front["evaluations"], wall=front.get("wall_time"), at_wall=area)


def peer_row(path, ref, petune_wall):
    s = json.load(open(f"{path}/summary.json"))
    if ref is not None and s.get("reference") != ref:
        raise ValueError(f"{path}: reference {s.get('reference')}, not {ref}")
    # The hypervolume the run had when petune's run of the seed ended (a
    # prefix of a sequential run is the run that wall time gives).
    at_wall = None
    if petune_wall is not None and s.get("jobs", 1) == 1:
        before = [hv for n, wall, hv in s.get("hypervolume_by_trials", []) if wall <= petune_wall]
        if s["wall_time"] <= petune_wall:
            at_wall = s.get("hypervolume")
        elif before:
            at_wall = before[-1]
    return dict(hv=s.get("hypervolume"), at_base=s.get("fewest_messages_at_start_convergence"),
                fewest=s.get("fewest_messages_in_box"), fastest=s.get("fastest_convergence_in_box"),
                evals=s["trials"], wall=s["wall_time"], at_wall=at_wall)


def main(out, seeds, methods, problems):
    print("| problem | method | HV at ref (median, min–max) | petune / method | fewest msgs at ≤ "
          "start's conv. | fewest msgs in box | fastest conv. in box [s] | evaluations | "
          "wall [s] | eval/s | HV at petune's wall time | seeds |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for problem in problems:
        pdir = problem_dir(problem)
        ref = reference(pdir)
        tag = os.path.basename(pdir)
        table, petune_wall = {}, {}
        for seed in seeds:
            try:
                petune_wall[seed] = petune_row(f"{out}/{tag}-petune-{seed}", ref)["wall"]
            except (OSError, ValueError, KeyError):
                pass
        for method in methods:
            rows = []
            for seed in seeds:
                path = f"{out}/{tag}-{method}-{seed}"
                try:
                    rows.append(peer_row(path, ref, petune_wall.get(seed))
                                if method.startswith("optuna-") else petune_row(path, ref))
                except (OSError, ValueError, KeyError):
                    continue
            rows = [r for r in rows if r["hv"] is not None]
            if rows:
                table[method] = rows
        base = med([r["hv"] for r in table.get("petune", [])])
        for method, rows in table.items():
            hvs = [r["hv"] for r in rows]
            wall, evals = med([r["wall"] for r in rows]), med([r["evals"] for r in rows])
            ratio = base / med(hvs) if base is not None and med(hvs) else None
            print(f"| {tag} | {method} | {med(hvs):.0f} ({min(hvs):.0f}–{max(hvs):.0f}) | "
                  f"{fmt(ratio, '%.2f')} | {fmt(med([r['at_base'] for r in rows]))} | "
                  f"{fmt(med([r['fewest'] for r in rows]))} | "
                  f"{fmt(med([r['fastest'] for r in rows]), '%.2f')} | {evals:.0f} | "
                  f"{fmt(wall, '%.1f')} | {fmt(evals / wall if wall else None)} | "
                  f"{fmt(med([r['at_wall'] for r in rows]))} | {len(rows)} |")
    print(f"\nseeds {' '.join(seeds)} (as found); medians over the seeds; reference points: "
          + ", ".join(f"{os.path.basename(problem_dir(p))} {reference(problem_dir(p))}"
                      for p in problems))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2].split(), sys.argv[3].split(), sys.argv[4].split())
