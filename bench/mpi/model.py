#!/usr/bin/env python3
"""docs/cluster.md's speed-up model: replays the measured evaluation times of
a threaded run (history.csv's wall_time, in order) through rank 0's hand-out
of batches of B evaluations to W = K - 1 workers.

Per batch: the dynamic hand-out (the next evaluation to the first idle
worker) finishes at the makespan of greedy list scheduling of its times, each
evaluation delayed by the round trip `latency`; then rank 0 spends `serial`
s per evaluation on its own (the method, the journal, progress: measured
between batches). One process (K = 1) takes sum(t) + B * serial a batch.
Evaluations are resampled in order (cycled) when the history is shorter
than the batches asked for.

With --lag L (one or more), the asynchronous mode as well (pareto.evaluation
"steady-state", docs/pareto.md): point k is handed out, in order, to the
first idle worker once rank 0 has accepted the results of points < k - L + 1
(EvaluationLog::EvaluateSteady); rank 0 accepts results in hand-out order,
`serial` s each, one at a time. The same evaluations as the batches.

HISTORY is a history.csv (tune's output) or a run.sqlite journal (its
evaluations' wall_time, in order).

  python3 bench/mpi/model.py HISTORY.csv --serial 0.0004 --latency 3e-5 \
      --batch 32 --ranks 2 3 4 64 512 --lag 40 128 1024
"""
import argparse
import csv
import heapq
import sqlite3


def makespan(times, workers, latency):
    free = [0.0] * min(workers, len(times))
    heapq.heapify(free)
    end = 0.0
    for t in times:
        start = heapq.heappop(free)
        done = start + t + latency
        end = max(end, done)
        heapq.heappush(free, done)
    return end


def asynchronous(times, workers, latency, serial, lag):
    """Time to accept every evaluation of `times` (in order) on `workers`."""
    free = [0.0] * workers
    heapq.heapify(free)
    accepted = []  # accept time of each point
    for k, t in enumerate(times):
        ready = accepted[k - lag] if k >= lag else 0.0
        start = max(heapq.heappop(free), ready)
        done = start + t + latency
        heapq.heappush(free, done)
        accepted.append(max(done, accepted[-1] if accepted else 0.0) + serial)
    return accepted[-1]


def read_times(path):
    if path.endswith(".sqlite"):
        c = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
        return [r[0] for r in c.execute("SELECT wall_time FROM evaluations ORDER BY id")]
    return [float(r["wall_time"]) for r in csv.DictReader(open(path))]


def main():
    p = argparse.ArgumentParser()
    p.add_argument("history")
    p.add_argument("--serial", type=float, required=True, help="rank 0 s per evaluation")
    p.add_argument("--latency", type=float, default=3e-5, help="round trip s per evaluation")
    p.add_argument("--batch", type=int, nargs="+", default=[32])
    p.add_argument("--ranks", type=int, nargs="+", default=[2, 3, 4, 64, 512])
    p.add_argument("--batches", type=int, default=20)
    p.add_argument("--lag", type=int, nargs="*", default=[],
                   help="asynchronous mode: these lags too")
    p.add_argument("--evaluations", type=int, default=10240,
                   help="asynchronous mode: evaluations replayed (cycled)")
    a = p.parse_args()
    times = read_times(a.history)
    mean = sum(times) / len(times)
    print(f"{len(times)} evaluations: mean {mean:.4f} s, max {max(times):.4f} s")
    for b in a.batch:
        seq = [times[i % len(times)] for i in range(b * a.batches)]
        batches = [seq[i:i + b] for i in range(0, len(seq), b)]
        one = sum(sum(x) + b * a.serial for x in batches)
        cells = []
        for k in a.ranks:
            w = k - 1
            many = sum(makespan(x, w, a.latency) + b * a.serial for x in batches)
            cells.append(f"K={k}: {one / many:.1f}x")
        print(f"batch {b}: " + ", ".join(cells))
    n = a.evaluations
    seq = [times[i % len(times)] for i in range(n)]
    one = sum(seq) + n * a.serial
    for lag in a.lag:
        cells = []
        for k in a.ranks:
            many = asynchronous(seq, max(1, k - 1), a.latency, a.serial, lag)
            cells.append(f"K={k}: {one / many:.1f}x")
        print(f"asynchronous, lag {lag} ({n} evaluations): " + ", ".join(cells))


if __name__ == "__main__":
    main()
