"""The bindings' bars, measured: `Problem.solve`'s cost over the same solves in Rust, and the
speed-up of 4 threads over 1 on seeded solves.

    python crates/stamp-py/bench/overhead.py [--problem P] [--seeds 40] [--iterations 1000]

Rust times come from `cargo run --release -p stamp-py --example solve_timing` (the function the
bindings call, in a Rust process); Python times from `Problem.solve` on the same seeds. Each side
runs `--rounds` times, interleaved; a solve's time is its best over the rounds and the sweep's
the sum of those (so another process's burst costs nothing), and the thread sweeps count their
best round. The machine's load is printed before and after.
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


def rust_binary():
    """Builds the Rust side and returns its path."""
    out = subprocess.run(
        ["cargo", "build", "--quiet", "--release", "-p", "stamp-py", "--example", "solve_timing",
         "--message-format=json"],
        cwd=ROOT, check=True, capture_output=True, text=True,
    )
    for line in out.stdout.splitlines():
        message = json.loads(line)
        if message.get("target", {}).get("name") == "solve_timing" and message.get("executable"):
            return message["executable"]
    raise RuntimeError("cargo built no solve_timing example")


def rust_seconds(binary, problem, seeds, iterations):
    out = subprocess.run(
        [binary, str(problem), str(seeds), str(iterations)],
        check=True, capture_output=True, text=True,
    )
    return json.loads(out.stdout)


def rust_threads_seconds(binary, problem, seeds, iterations, threads):
    out = subprocess.run(
        [binary, str(problem), str(seeds), str(iterations), str(threads)],
        check=True, capture_output=True, text=True,
    )
    return float(out.stdout)


def python_seconds(problem, seeds, iterations):
    times = []
    for seed in range(1, seeds + 1):
        start = time.perf_counter()
        problem.solve(seed=seed, iterations=iterations)
        times.append(time.perf_counter() - start)
    return times


def best_sum(rounds):
    """The sum over solves of each solve's best time over the rounds."""
    return sum(min(times) for times in zip(*rounds))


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
    parser.add_argument("--rounds", type=int, default=10)
    parser.add_argument("--rust-bin", help="the built solve_timing example (default: build it)")
    args = parser.parse_args()
    binary = args.rust_bin or rust_binary()
    problem = stamp.Problem.load(args.problem)
    print(f"load before: {os.getloadavg()[0]:.2f}; {os.cpu_count()} cores")
    rust, python, one, four, rust_one, rust_four = [], [], [], [], [], []
    for _ in range(args.rounds):
        rust.append(rust_seconds(binary, args.problem, args.seeds, args.iterations))
        python.append(python_seconds(problem, args.seeds, args.iterations))
        one.append(threads_seconds(problem, args.seeds, args.iterations, 1))
        four.append(threads_seconds(problem, args.seeds, args.iterations, 4))
        rust_one.append(rust_threads_seconds(binary, args.problem, args.seeds, args.iterations, 1))
        rust_four.append(rust_threads_seconds(binary, args.problem, args.seeds, args.iterations, 4))
    print(f"load after: {os.getloadavg()[0]:.2f}")
    print(f"{args.seeds} solves of {args.problem}, {args.iterations} iterations per slice")
    r, p = best_sum(rust), best_sum(python)
    print(f"rust   {r:.4f} s  (round sums: {', '.join(f'{sum(t):.3f}' for t in rust)})")
    print(f"python {p:.4f} s  (round sums: {', '.join(f'{sum(t):.3f}' for t in python)})")
    print(f"overhead {100 * (p / r - 1):+.2f} %")
    print(f"1 thread {min(one):.3f} s, 4 threads {min(four):.3f} s (best of {args.rounds}): "
          f"speed-up {min(one) / min(four):.2f}x")
    print(f"(rust threads: 1 thread {min(rust_one):.3f} s, 4 threads {min(rust_four):.3f} s: "
          f"speed-up {min(rust_one) / min(rust_four):.2f}x)")


if __name__ == "__main__":
    main()
