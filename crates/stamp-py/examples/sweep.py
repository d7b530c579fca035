"""Sweeps of problems × seeds from Python: serial, on a thread pool, and on a Dask cluster.

    python crates/stamp-py/examples/sweep.py                 # threads: speed-up over 1 thread
    python crates/stamp-py/examples/sweep.py --dask 2        # a local cluster of 2 processes

`Problem.solve` releases the GIL while it plans, so threads run solves in parallel. Problems and
runs pickle (a problem as its path or its TOML text, a run exactly), so the same sweep maps onto
any engine that ships Python objects to worker processes: here dask.distributed, whose
`Client` also takes a dask-jobqueue cluster (e.g. `SLURMCluster`) to run on a batch system.
"""

import argparse
import json
import os
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import stamp

ROOT = Path(__file__).resolve().parents[3]


def comparable(run):
    """A run's report without the metrics that measure the machine (time, mem, pct)."""
    report = json.loads(run.to_json())
    for key in ("time", "mem", "pct"):
        report["metrics"].pop(key)
    return report


def sweep_serial(problems, seeds, iterations):
    return [p.solve(seed=s, iterations=iterations) for p in problems for s in seeds]


def sweep_threads(problems, seeds, iterations, threads):
    with ThreadPoolExecutor(max_workers=threads) as pool:
        futures = [
            pool.submit(p.solve, seed=s, iterations=iterations) for p in problems for s in seeds
        ]
        return [f.result() for f in futures]


def sweep_dask(client, problems, seeds, iterations):
    # A bound method of a Problem pickles as (problem, "solve"); the problem travels as its
    # path (workers must see the file) or its TOML text (self-contained).
    futures = [
        client.submit(p.solve, seed=s, iterations=iterations, pure=False)
        for p in problems
        for s in seeds
    ]
    return client.gather(futures)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--problem", default=str(ROOT / "fixtures/office1/problem.toml"))
    parser.add_argument("--runs", type=int, default=40, help="seeds 1..RUNS")
    parser.add_argument("--iterations", type=int, default=1000)
    parser.add_argument("--threads", type=int, default=4)
    parser.add_argument("--dask", type=int, metavar="WORKERS", help="use a local Dask cluster")
    args = parser.parse_args()

    problems = [stamp.Problem.load(args.problem)]
    seeds = range(1, args.runs + 1)
    start = time.perf_counter()
    serial = sweep_serial(problems, seeds, args.iterations)
    one = time.perf_counter() - start
    if args.dask:
        from dask.distributed import Client, LocalCluster

        with LocalCluster(n_workers=args.dask, threads_per_worker=1, processes=True) as cluster:
            with Client(cluster) as client:
                start = time.perf_counter()
                runs = sweep_dask(client, problems, seeds, args.iterations)
                many = time.perf_counter() - start
        label = f"dask, {args.dask} worker processes"
    else:
        start = time.perf_counter()
        runs = sweep_threads(problems, seeds, args.iterations, args.threads)
        many = time.perf_counter() - start
        label = f"{args.threads} threads"
    assert [comparable(r) for r in runs] == [comparable(r) for r in serial]
    solved = sum(r.solved for r in runs)
    print(f"{len(runs)} solves ({solved} solved), {os.cpu_count()} cores")
    print(f"1 thread: {one:.2f} s   {label}: {many:.2f} s   speed-up {one / many:.2f}x")
    print("results identical to the serial sweep")


if __name__ == "__main__":
    main()
