"""The bindings' bars, measured: `Problem.solve`'s cost over the same solves in Rust, and the
speed-up of 4 threads over 1 on seeded solves.

    python crates/stamp-py/bench/overhead.py [--problem P] [--seeds 40] [--iterations 1000]

Rust times come from `cargo run --release -p stamp-py --example solve_timing` (the function the
bindings call, in a Rust process); Python times from `Problem.solve` on the same seeds. Each side
runs `--rounds` times, interleaved, and the best round counts (the machine may be shared).
"""

import argparse
import json
import os
import subprocess
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import stamp

ROOT = Path(__file__).resolve().parents[3]


def rust_seconds(problem, seeds, iterations):
    out = subprocess.run(
        ["cargo", "run", "--quiet", "--release", "-p", "stamp-py", "--example", "solve_timing",
         "--", str(problem), str(seeds), str(iterations)],
        cwd=ROOT, check=True, capture_output=True, text=True,
    )
    return sum(json.loads(out.stdout))


def python_seconds(problem, seeds, iterations):
    total = 0.0
    for seed in range(1, seeds + 1):
        start = time.perf_counter()
        problem.solve(seed=seed, iterations=iterations)
        total += time.perf_counter() - start
    return total


def threads_seconds(problem, seeds, iterations, threads):
    start = time.perf_counter()
    with ThreadPoolExecutor(max_workers=threads) as pool:
        list(pool.map(lambda s: problem.solve(seed=s, iterations=iterations), range(1, seeds + 1)))
    return time.perf_counter() - start


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--problem", default=str(ROOT / "fixtures/office1/problem.toml"))
    parser.add_argument("--seeds", type=int, default=40)
    parser.add_argument("--iterations", type=int, default=1000)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    problem = stamp.Problem.load(args.problem)
    print(f"load before: {os.getloadavg()[0]:.2f}; {os.cpu_count()} cores")
    rust, python, one, four = [], [], [], []
    for _ in range(args.rounds):
        rust.append(rust_seconds(args.problem, args.seeds, args.iterations))
        python.append(python_seconds(problem, args.seeds, args.iterations))
        one.append(threads_seconds(problem, args.seeds, args.iterations, 1))
        four.append(threads_seconds(problem, args.seeds, args.iterations, 4))
    print(f"load after: {os.getloadavg()[0]:.2f}")
    print(f"{args.seeds} solves of {args.problem}, {args.iterations} iterations per slice")
    print(f"rust   {min(rust):.3f} s  (rounds: {', '.join(f'{t:.3f}' for t in rust)})")
    print(f"python {min(python):.3f} s  (rounds: {', '.join(f'{t:.3f}' for t in python)})")
    print(f"overhead {100 * (min(python) / min(rust) - 1):+.1f} %")
    print(f"1 thread {min(one):.3f} s, 4 threads {min(four):.3f} s: "
          f"speed-up {min(one) / min(four):.2f}x")


if __name__ == "__main__":
    main()
