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

  python3 bench/mpi/model.py HISTORY.csv --serial 0.0004 --latency 3e-5 \
      --batch 32 --ranks 2 3 4 64 512
"""
import argparse
import csv
import heapq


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


def main():
    p = argparse.ArgumentParser()
    p.add_argument("history")
    p.add_argument("--serial", type=float, required=True, help="rank 0 s per evaluation")
    p.add_argument("--latency", type=float, default=3e-5, help="round trip s per evaluation")
    p.add_argument("--batch", type=int, nargs="+", default=[32])
    p.add_argument("--ranks", type=int, nargs="+", default=[2, 3, 4, 64, 512])
    p.add_argument("--batches", type=int, default=20)
    a = p.parse_args()
    times = [float(r["wall_time"]) for r in csv.DictReader(open(a.history))]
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


if __name__ == "__main__":
    main()
